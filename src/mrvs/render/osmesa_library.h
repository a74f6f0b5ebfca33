#pragma once
// libOSMesa, opened at run time (dlopen) instead of linked. Loading it is most of a camera process's start:
// it needs libLLVM, whose relocations and page faults cost about 50 ms of CPU, more than all the other
// libraries together. Started on a thread of its own as the process starts, the load runs beside the
// rest of the start (the other libraries' initialisation, the scenario, the bus, the plane's texture, the
// video writer) and the renderer waits only for what is left of it.
#include <GL/osmesa.h>

namespace mrvs::render {

/// The OSMesa entry points the renderer calls; everything else it reaches through OSMesaGetProcAddress.
struct OsMesaApi {
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaGetCurrentContext) GetCurrentContext = nullptr;
  decltype(&::OSMesaGetProcAddress) GetProcAddress = nullptr;
};

/// The name dlopen is given: the library Debian's libosmesa6 installs (libOSMesa.so.8), unless the
/// environment variable MRVS_OSMESA_LIBRARY names another (a path, or a name the loader searches for).
extern const char* const kOsMesaLibrary;

/// What the renderer asks of llvmpipe through the environment, before the library starts: GALLIVM_PERF =
/// no_aos_sampling, unless the user set GALLIVM_PERF. llvmpipe filters an 8-bit texture in 8-bit fixed
/// point (its "AoS" sampling) unless told not to; its float path is faster for the renderer's one-channel
/// plane texture (a frame about 10 % shorter at both image sizes, bench/render/render_floor) and rounds
/// the bilinear weights once instead of to 8 bits each.
extern const char* const kGallivmPerf;

/// Starts opening the library on a thread of its own and returns at once; later calls do nothing. Sets
/// kGallivmPerf first, on the calling thread (call it before the process starts other threads).
void StartLoadingOsMesa();

/// The library's entry points, once it is open: waits for a load StartLoadingOsMesa started, or opens it
/// on this thread (setting kGallivmPerf first). RunError naming the library and why it could not be opened (the same
/// error every call); the library stays open until the process ends.
const OsMesaApi& OsMesa();

}  // namespace mrvs::render
