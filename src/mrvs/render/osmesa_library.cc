#include "mrvs/render/osmesa_library.h"

#include <dlfcn.h>

#include <cstdlib>
#include <future>
#include <mutex>
#include <string>
#include <type_traits>

#include "mrvs/common/error.h"

namespace mrvs::render {

const char* const kOsMesaLibrary = "libOSMesa.so.8";
const char* const kGallivmPerf = "no_aos_sampling";

namespace {

struct Loaded {
  OsMesaApi api;
  std::string error;  // empty: loaded
};

Loaded Load() {
  Loaded l;
  const char* env = std::getenv("MRVS_OSMESA_LIBRARY");
  const std::string name = env != nullptr && *env != '\0' ? env : kOsMesaLibrary;
  // RTLD_NOW: every symbol bound here, on the loading thread, not at the first call on the camera's.
  void* lib = ::dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib == nullptr) {
    const char* why = ::dlerror();
    l.error = "renderer: cannot open " + name + " (Debian package libosmesa6): " + (why ? why : "unknown error");
    return l;
  }
  auto fetch = [&](auto* out, const char* symbol) {
    if (!l.error.empty()) return;
    void* p = ::dlsym(lib, symbol);
    if (p == nullptr) {
      l.error = "renderer: " + name + " has no " + symbol;
      return;
    }
    *out = reinterpret_cast<std::remove_pointer_t<decltype(out)>>(p);
  };
  fetch(&l.api.CreateContextAttribs, "OSMesaCreateContextAttribs");
  fetch(&l.api.DestroyContext, "OSMesaDestroyContext");
  fetch(&l.api.MakeCurrent, "OSMesaMakeCurrent");
  fetch(&l.api.GetCurrentContext, "OSMesaGetCurrentContext");
  fetch(&l.api.GetProcAddress, "OSMesaGetProcAddress");
  return l;  // never closed: contexts and llvmpipe's threads live until the process ends
}

// Read by llvmpipe when the first context is created; set on the thread that starts the load, before it.
void SetLlvmpipeOptions() { ::setenv("GALLIVM_PERF", kGallivmPerf, /*overwrite=*/0); }

std::mutex& LoadMutex() {
  static std::mutex m;
  return m;
}

// The load, started or not; a shared future, so that any thread may wait on it.
std::shared_future<Loaded>& Pending() {
  static std::shared_future<Loaded> f;
  return f;
}

}  // namespace

void StartLoadingOsMesa() {
  std::lock_guard<std::mutex> lock(LoadMutex());
  if (Pending().valid()) return;
  SetLlvmpipeOptions();
  Pending() = std::async(std::launch::async, Load).share();
}

const OsMesaApi& OsMesa() {
  std::shared_future<Loaded> f;
  {
    std::lock_guard<std::mutex> lock(LoadMutex());
    if (!Pending().valid()) {
      SetLlvmpipeOptions();
      Pending() = std::async(std::launch::deferred, Load).share();
    }
    f = Pending();
  }
  const Loaded& l = f.get();  // a deferred load runs here, once
  if (!l.error.empty()) throw RunError(l.error);
  return l.api;
}

}  // namespace mrvs::render
