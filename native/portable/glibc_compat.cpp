// SPDX-License-Identifier: GPL-3.0-or-later
// Linked into the portable module only (cmake/portable.cmake). Built on Debian bookworm (glibc 2.36), the module
// and the static libstdc++ in it would need glibc 2.29 to 2.36; the official Blender 4.2 runs on glibc 2.28. The
// linker's --wrap sends each reference below to a __wrap_ function here, which calls a version every x86-64 glibc
// since 2.2.5 has (compat symbols in newer ones), so the newest version the module needs is getentropy's, 2.25.
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#define SEGREFINE_HIDDEN __attribute__((visibility("hidden")))

extern "C" {

// GCC 11+'s libstdc++ skips atomic reference counting when glibc 2.32+ says the process is single-threaded.
// Saying it never is (0) keeps the counts atomic: always correct. Hidden: the module's own copy.
SEGREFINE_HIDDEN char __libc_single_threaded = 0;

// glibc 2.29: exp, log and pow without the errno wrapper; the 2.2.5 versions give the same results.
double segrefine_exp(double);
double segrefine_log(double);
double segrefine_pow(double, double);
__asm__(".symver segrefine_exp, exp@GLIBC_2.2.5");
__asm__(".symver segrefine_log, log@GLIBC_2.2.5");
__asm__(".symver segrefine_pow, pow@GLIBC_2.2.5");
SEGREFINE_HIDDEN double __wrap_exp(double x) { return segrefine_exp(x); }
SEGREFINE_HIDDEN double __wrap_log(double x) { return segrefine_log(x); }
SEGREFINE_HIDDEN double __wrap_pow(double x, double y) { return segrefine_pow(x, y); }

// glibc 2.33: stat, lstat and fstat64 as functions (libstdc++'s filesystem and file buffers); before, they were
// inline calls of __xstat and friends with the structure version 1 (x86-64's _STAT_VER).
int segrefine_xstat(int, const char *, struct stat *);
int segrefine_lxstat(int, const char *, struct stat *);
int segrefine_fxstat64(int, int, struct stat64 *);
__asm__(".symver segrefine_xstat, __xstat@GLIBC_2.2.5");
__asm__(".symver segrefine_lxstat, __lxstat@GLIBC_2.2.5");
__asm__(".symver segrefine_fxstat64, __fxstat64@GLIBC_2.2.5");
SEGREFINE_HIDDEN int __wrap_stat(const char *path, struct stat *buf) { return segrefine_xstat(1, path, buf); }
SEGREFINE_HIDDEN int __wrap_lstat(const char *path, struct stat *buf) { return segrefine_lxstat(1, path, buf); }
SEGREFINE_HIDDEN int __wrap_fstat64(int fd, struct stat64 *buf) { return segrefine_fxstat64(1, fd, buf); }

// glibc 2.34 moved pthread_once into libc.so.6; the 2.2.5 version is in libpthread.so.0 before that (a NEEDED of
// the module; from 2.34 on that library exists for compatibility and defines nothing).
int segrefine_pthread_once(pthread_once_t *, void (*)());
__asm__(".symver segrefine_pthread_once, pthread_once@GLIBC_2.2.5");
SEGREFINE_HIDDEN int __wrap_pthread_once(pthread_once_t *once, void (*init)()) {
  return segrefine_pthread_once(once, init);
}

// glibc 2.36: arc4random (std::random_device); getentropy (2.25) reads the same kernel source.
SEGREFINE_HIDDEN unsigned __wrap_arc4random() {
  unsigned value;
  if (getentropy(&value, sizeof value) != 0) std::abort();  // as arc4random does: it cannot fail
  return value;
}
}
