// Controller::Step() must not allocate. Every heap allocation of the process is counted:
// with AddressSanitizer through its allocation hook, otherwise by interposing malloc (glibc), which
// catches operator new and Eigen's aligned allocations alike.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>

#include "mrvs/control/controller.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// From the sanitizer runtime's allocator interface (the header ships with clang, not with gcc).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void OnMalloc(const volatile void*, size_t) {
  if (g_counting.load()) ++g_allocations;
}
void OnFree(const volatile void*) {}
const int kHooks = __sanitizer_install_malloc_and_free_hooks(OnMalloc, OnFree);
}  // namespace
#else
extern "C" void* __libc_malloc(size_t size);
extern "C" void* malloc(size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace mrvs::control {
namespace {

long AllocationsDuring(Controller* c, int steps) {
  c->Reset(0.1);
  g_allocations = 0;
  g_counting = true;
  double sink = 0.0;
  for (int i = 0; i < steps; ++i) {
    const bool valid = i % 17 != 5;  // include missing measurements
    sink += c->Step(0.01 * std::sin(0.21 * i), valid)[0];
    sink += c->disturbance_estimate();
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

TEST(ControllerStep, DoesNotAllocate) {
  // The counter works: an allocation in the counted window is seen.
  g_allocations = 0;
  g_counting = true;
  auto* probe = new std::vector<double>(100);
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 1);
  delete probe;

  for (ControllerType type :
       {ControllerType::kSingleRate, ControllerType::kMultirate, ControllerType::kMultirateFeedbackRepetitive,
        ControllerType::kMultirateFeedforwardRepetitive}) {
    for (double delay : {0.0, 0.015}) {
      SCOPED_TRACE(std::string(ControllerTypeName(type)) + " delay " + std::to_string(delay));
      TimingParams t;
      t.measurement_delay_sec = delay;
      ControllerParams c;
      c.type = type;
      c.switch_time_sec = 1.0;  // the switch happens inside the counted window (frame 25 of 60)
      auto ctrl = MakeController(DesignController(PlantParams{}, t, c));
      EXPECT_EQ(AllocationsDuring(ctrl.get(), 60), 0);
      EXPECT_EQ(ctrl->switched(), type == ControllerType::kMultirateFeedforwardRepetitive);
    }
  }
}

}  // namespace
}  // namespace mrvs::control
