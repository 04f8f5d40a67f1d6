/* runtime/mesh/gmsh_helper.c: the deshell-gmsh program: one Gmsh session on one file, in the system-call sandbox, its result written to deshell through descriptor 3.
 *
 * Started by deshell's reader (mesh_gmsh.c), which also sets its time and memory limits, makes it die with
 * deshell and gives it /dev/null for stdin, stdout and stderr. The command line is in gmsh_proto.h. Without
 * --trust the sandbox (gmsh_sandbox.c) is installed after gmshInitialize (which writes FLTK's preference
 * files) and before Gmsh opens the file; a call it denies raises
 * SIGSYS, and the handler here writes an ERROR record naming the call and exits with DS_GMSH_EXIT_BLOCKED
 * (the handler's only state is the fixed descriptor DS_GMSH_FD). If the sandbox cannot be installed, a .msh
 * is still read (Gmsh loads mesh files without running anything), a .geo only with --trust.
 * Exit status: 0 mesh written, 1 error written, 2 bad command line, DS_GMSH_EXIT_BLOCKED sandbox.
 */
#include "mesh/gmsh_proto.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
/* Sanitizer builds: a crash inside Gmsh must not make the sanitizer start its symbolizer (a program: the
 * sandbox would stop it and blame the file), and the helper leaves with _exit, so no leak check. */
const char *__asan_default_options(void);
const char *__asan_default_options(void) { return "symbolize=0:detect_leaks=0"; }
#endif

static size_t append(char *buf, size_t n, size_t cap, const char *s)
{
  while (*s && n + 1 < cap)
    buf[n++] = *s++;
  return n;
}

/* SIGSYS from the sandbox: name the denied call on the stream and leave (async-signal-safe only). */
static void on_sigsys(int sig, siginfo_t *si, void *uc)
{
  (void)sig;
  (void)uc;
  static const char *const what[] = {"make a system call", "start a program", "write, create or delete a file",
                                     "open a network connection",
                                     "signal another process or type into a terminal", "change the system"};
  const char *name = "?";
  int w = ds_gmsh_denied_lookup(si ? si->si_syscall : -1, &name);
  char text[256];
  size_t n = 0;
  n = append(text, n, sizeof text, "the file tried to ");
  n = append(text, n, sizeof text, what[w >= 1 && w <= 5 ? w : 0]);
  n = append(text, n, sizeof text, " (system call ");
  n = append(text, n, sizeof text, name);
  n = append(text, n, sizeof text, ")");
  int head[3] = {DS_GMSH_REC_ERROR, (int)(n + sizeof(int)), DS_ERR_INPUT};
  if (write(DS_GMSH_FD, head, sizeof head) == (ssize_t)sizeof head)
    (void)!write(DS_GMSH_FD, text, n);
  _exit(DS_GMSH_EXIT_BLOCKED);
}

/* SIGABRT: Gmsh aborts when an allocation fails (an uncaught std::bad_alloc). If the failed allocation
 * left errno = ENOMEM, say so on the stream (deshell names mesh.memory_limit); abort as before anyway. */
static void on_sigabrt(int sig)
{
  const int err = errno;
  if (err == ENOMEM) {
    static const char text[] = "Gmsh ran out of memory";
    int head[3] = {DS_GMSH_REC_ERROR, (int)(sizeof text - 1 + sizeof(int)), DS_ERR_MEMORY};
    if (write(DS_GMSH_FD, head, sizeof head) == (ssize_t)sizeof head)
      (void)!write(DS_GMSH_FD, text, sizeof text - 1);
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

/* An error before the session (command line, sandbox): an ERROR record, then exit. */
static int fail(int status, const char *a, const char *b, const char *c)
{
  char text[1024];
  snprintf(text, sizeof text, "%s%s%s", a, b ? b : "", c ? c : "");
  size_t n = strlen(text);
  int head[3] = {DS_GMSH_REC_ERROR, (int)(n + sizeof(int)), status};
  if (write(DS_GMSH_FD, head, sizeof head) != (ssize_t)sizeof head || write(DS_GMSH_FD, text, n) != (ssize_t)n)
    fprintf(stderr, "deshell-gmsh: %s\n", text);
  return status == DS_ERR_INPUT ? 1 : 2;
}

/* The request's confine hook: SIGSYS handler and system-call filter. Without them a .msh is still read
 * (Gmsh loads mesh files without running anything), a .geo is refused. */
static int confine(ds_ctx *ctx, const ds_gmsh_request *rq)
{
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_sigaction = on_sigsys;
  sa.sa_flags = SA_SIGINFO;
  sigemptyset(&sa.sa_mask);
  if (sigaction(SIGSYS, &sa, NULL) == 0 && ds_gmsh_sandbox_install() == 0)
    return DS_OK;
  const int err = errno;
  const size_t nl = strlen(rq->name);
  if (nl > 4 && strcasecmp(rq->name + nl - 4, ".msh") == 0)
    return DS_OK;
  return DS_ERROR(ctx, DS_ERR_INPUT,
                  "%s: the Gmsh sandbox cannot be installed on this system (%s): a .geo is read only with "
                  "mesh.trust_geo = true", rq->name,
                  err == ENOSYS ? "no system-call filter for this architecture" : strerror(err));
}

static int usage(const char *why)
{
  return fail(DS_ERR_INTERNAL, "deshell-gmsh: ", why,
              " (usage: deshell-gmsh --name PATH --order K [--size H] [--raise linear] [--option NAME=VALUE]... "
              "[--trust] [--verbose] FILE; started by deshell, see runtime/mesh/gmsh_proto.h)");
}

int main(int argc, char **argv)
{
  ds_gmsh_request rq;
  memset(&rq, 0, sizeof rq);
  int trust = 0, have_order = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--trust")) {
      trust = 1;
    } else if (!strcmp(a, "--verbose")) {
      rq.verbose = 1;
    } else if (i + 1 < argc && !strcmp(a, "--name")) {
      rq.name = argv[++i];
    } else if (i + 1 < argc && !strcmp(a, "--order")) {
      char *end;
      long k = strtol(argv[++i], &end, 10);
      if (*end || k < 0 || k > DS_MESH_MAX_ORDER)
        return usage("--order: expected 0..4");
      rq.order = (int)k;
      have_order = 1;
    } else if (i + 1 < argc && !strcmp(a, "--size")) {
      char *end;
      rq.size = strtod(argv[++i], &end);
      if (*end || !(rq.size > 0))
        return usage("--size: expected a number > 0");
    } else if (i + 1 < argc && !strcmp(a, "--raise")) {
      if (strcmp(argv[++i], "linear"))
        return usage("--raise: expected linear");
      rq.raise_linear = 1;
    } else if (i + 1 < argc && !strcmp(a, "--option")) {
      char *eq = strchr(argv[++i], '=');
      if (!eq || eq == argv[i])
        return usage("--option: expected NAME=VALUE");
      if (rq.nopt == DS_GMSH_MAX_OPTS)
        return usage("too many --option");
      *eq = '\0';
      rq.opt_name[rq.nopt] = argv[i];
      rq.opt_val[rq.nopt++] = eq + 1;
    } else if (a[0] != '-' && !rq.file && i == argc - 1) {
      rq.file = a;
    } else {
      return usage(a);
    }
  }
  if (!rq.file || !have_order)
    return usage("FILE and --order are required");
  if (!rq.name)
    rq.name = rq.file;
  signal(SIGPIPE, SIG_IGN);
  signal(SIGABRT, on_sigabrt);
  if (!trust)
    rq.confine = confine;
  ds_ctx *ctx = NULL;
  if (ds_ctx_create(&ctx) != DS_OK)
    return fail(DS_ERR_MEMORY, rq.name, ": out of memory", NULL);
  ds_ctx_set_log(ctx, NULL);
  int rc = ds_gmsh_session_run(ctx, &rq, DS_GMSH_FD);
  /* _exit: no destructors of Gmsh's libraries after the result is out */
  _exit(rc == DS_OK ? 0 : 1);
}
