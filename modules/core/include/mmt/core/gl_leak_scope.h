#pragma once
// X11 and the GL driver (Mesa) keep a few small allocations for the life of the process: two of
// 56 bytes each time a display is opened, which LeakSanitizer reports at exit with no usable stack
// (the driver has no frame pointers), so no suppression can name them. VTK's render calls run
// inside this scope in sanitizer builds: what they allocate is not leak-checked; every other
// allocation still is, and AddressSanitizer's other checks apply throughout.

#if defined(__SANITIZE_ADDRESS__)
#define MMT_HAS_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MMT_HAS_LSAN 1
#endif
#endif

#ifdef MMT_HAS_LSAN
#include <sanitizer/lsan_interface.h>
#define MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED() __lsan::ScopedDisabler mmt_gl_leak_scope_
#else
#define MMT_GL_ALLOCATIONS_NOT_LEAK_CHECKED() static_cast<void>(0)
#endif
