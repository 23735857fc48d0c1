#pragma once
// Include the generated LCM types through this header only: lcm-gen's code trips GCC 12's
// -Wmaybe-uninitialized (a false positive on the fingerprint check), which -Werror would fail.

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <changemon/change_event_t.hpp>
#include <changemon/instance_list_t.hpp>
#include <changemon/query_t.hpp>
#include <changemon/rgbd_frame_t.hpp>
#include <changemon/status_t.hpp>
#include <lcm/lcm-cpp.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
