// LD_PRELOAD shim for tests/crash_test.sh: kills the process with SIGKILL at its Nth pwrite()
// to a results file (HDF5's sec2 driver writes with pwrite), so that a test can stop a writer
// at an exact point of its I/O, inside HDF5's metadata flushes included.
//   VSROBUST_KILL_AT_WRITE=N   the Nth pwrite (1-based) to a file not named *.lock is not made:
//                              the process is killed instead (nothing of that write reaches
//                              the file)
//   VSROBUST_KILL_TORN=1       ... that write is made up to its first page boundary (of the
//                              file, 4 KiB), then the kill: a write cut short as SIGKILL can cut
//                              it, between the pages the kernel copies (a write within one page
//                              cannot be cut: it is not made at all)
//   VSROBUST_COUNT_WRITES=F    at exit, the number of such pwrites is written to the file F
//   VSROBUST_KILL_AT_TORN=N    the Nth of those pwrites that spans a page boundary (the writes
//                              a kill can cut) is made up to its first page boundary, then the
//                              kill (VSROBUST_COUNT_TORN=F: at exit, their number, to F)
//   VSROBUST_FAULT_AT_READ=S   the first pread() of a file not named *.lock raises signal S
//                              instead: a fault inside the HDF5 library while it reads (HDF5's
//                              sec2 driver reads with pread), as a damaged file can cause one
#define _GNU_SOURCE
#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef ssize_t (*pwrite_fn)(int, const void*, size_t, off_t);
typedef ssize_t (*pread_fn)(int, void*, size_t, off_t);

static long writes = 0, spanning = 0;

static int is_lock_file(int fd) {
  char link[64], target[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, target, sizeof target - 1);
  if (n <= 0) return 0;
  target[n] = '\0';
  return n >= 5 && strcmp(target + n - 5, ".lock") == 0;
}

static void write_count(const char* var, long n) {
  const char* out = getenv(var);
  if (!out) return;
  FILE* f = fopen(out, "w");
  if (!f) return;
  fprintf(f, "%ld\n", n);
  fclose(f);
}

static void report(void) {
  write_count("VSROBUST_COUNT_WRITES", writes);
  write_count("VSROBUST_COUNT_TORN", spanning);
}

__attribute__((constructor)) static void init(void) { atexit(report); }

ssize_t pwrite(int fd, const void* buf, size_t count, off_t offset) {
  static pwrite_fn real = NULL;
  if (!real) real = (pwrite_fn)dlsym(RTLD_NEXT, "pwrite");
  if (is_lock_file(fd)) return real(fd, buf, count, offset);
  ++writes;
  const off_t page = 4096, boundary = (offset / page + 1) * page;
  const int spans = boundary < offset + (off_t)count;
  spanning += spans;
  const char* at = getenv("VSROBUST_KILL_AT_WRITE");
  const char* at_torn = getenv("VSROBUST_KILL_AT_TORN");
  if (at_torn && spans && atol(at_torn) == spanning) {
    real(fd, buf, (size_t)(boundary - offset), offset);
    kill(getpid(), SIGKILL);
  }
  if (at && atol(at) == writes) {
    const char* torn = getenv("VSROBUST_KILL_TORN");
    if (torn && strcmp(torn, "1") == 0 && spans) real(fd, buf, (size_t)(boundary - offset), offset);
    kill(getpid(), SIGKILL);
  }
  return real(fd, buf, count, offset);
}

ssize_t pread(int fd, void* buf, size_t count, off_t offset) {
  static pread_fn real = NULL;
  if (!real) real = (pread_fn)dlsym(RTLD_NEXT, "pread");
  const char* sig = getenv("VSROBUST_FAULT_AT_READ");
  if (sig && !is_lock_file(fd)) raise(atoi(sig));
  return real(fd, buf, count, offset);
}
