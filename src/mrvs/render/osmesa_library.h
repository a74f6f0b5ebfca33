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

/// Starts opening the library on a thread of its own and returns at once; later calls do nothing.
void StartLoadingOsMesa();

/// The library's entry points, once it is open: waits for a load StartLoadingOsMesa started, or opens it
/// on this thread. RunError naming the library and why it could not be opened (the same error every
/// call); the library stays open until the process ends.
const OsMesaApi& OsMesa();

}  // namespace mrvs::render
