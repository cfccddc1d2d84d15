/** @file
 * radreg: the one compile-time assertion of the tree (C99 has no
 * _Static_assert). RR_STATIC_ASSERT(cond, name) at file scope declares a
 * typedef whose array size is negative when cond is false, so the build
 * fails with `name` in the message. No code, no object, no dependency: the
 * core, the CAN library, the SocketCAN driver and regd all use it.
 */
#ifndef RADREG_STATIC_ASSERT_H
#define RADREG_STATIC_ASSERT_H

/** Compile-time check: a negative array size (an error naming `name`) unless `cond` holds. */
#define RR_STATIC_ASSERT(cond, name) typedef char rr_static_assert_##name[(cond) ? 1 : -1]

#endif /* RADREG_STATIC_ASSERT_H */
