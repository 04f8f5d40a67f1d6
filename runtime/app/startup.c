/* runtime/app/startup.c: the process settings the deshell program makes before any library initialises (OpenBLAS's idle spin).
 *
 * OpenBLAS (the system BLAS on Debian, libblas.so.3) starts its worker threads when it is loaded, before
 * main, and a worker with nothing to do spins (sched_yield) for OPENBLAS_THREAD_TIMEOUT = 2^28 cycles,
 * about 0.1 s, before it sleeps; again after every threaded BLAS call. A short run (the plane-strain
 * sector: ~30 ms of work) pays that spin as CPU time on the other core: measured 50 -> 40 ms CPU per
 * process. OpenBLAS reads the timeout only from the environment and only at its initialisation, so it is
 * set here, from the program's .preinit_array, which the dynamic loader runs before the initialisers of
 * the shared libraries: 2^21 cycles (~1 ms), unless the user has set OPENBLAS_THREAD_TIMEOUT. Within a
 * factorisation the threaded calls follow each other faster than that, so the workers stay awake there;
 * between Newton iterations they sleep after 1 ms instead of 0.1 s and are woken by the next call. The
 * number of threads, and so every result, is unchanged; another BLAS ignores the variable.
 *
 * Only in the deshell executable (CMakeLists.txt adds this file to it, not to the library): the loader
 * runs .preinit_array of executables only. The variable is inherited by the processes deshell starts (the
 * Gmsh helper, which does not use BLAS).
 */
#include <stdlib.h>

static void startup_settings(int argc, char **argv, char **envp)
{
  (void)argc;
  (void)argv;
  (void)envp;
  setenv("OPENBLAS_THREAD_TIMEOUT", "21", 0); /* 0: the user's value wins */
}

__attribute__((section(".preinit_array"), used)) static void (*const startup_entry)(int, char **, char **) =
    startup_settings;
