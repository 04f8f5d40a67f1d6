/* runtime/mesh/gmsh_sandbox.c: the system-call filter of the deshell-gmsh helper: a Gmsh session on an untrusted file cannot start programs, change files, open network connections or touch other processes.
 *
 * Gmsh's .geo language can run shell commands (SystemCall, System, NonBlockingSystemCall, OnelabRun) and
 * write files (Printf(...) > file, Save, Print, CreateDir), and Gmsh 4.8 has no option to switch that off.
 * deshell refuses such files before it starts Gmsh (mesh_gmsh.c); this filter is the enforcement for what a
 * text scan cannot see (a command inside a file the .geo includes by a computed name, or a parser bug).
 *
 * A seccomp-BPF filter (Linux >= 3.5; x86_64 and aarch64), installed after Gmsh's libraries are loaded and
 * before the file is opened, with no_new_privs. It is a deny list: reading files, memory, threads, time and
 * writing to the already open descriptors stay allowed. Denied calls raise SIGSYS (SECCOMP_RET_TRAP); the
 * helper's handler (gmsh_helper.c) reports the call and exits, so deshell says what the file tried:
 *   programs     execve, execveat, fork, vfork, clone without CLONE_THREAD (posix_spawn, system());
 *                clone3 fails with ENOSYS (glibc then uses clone, whose flags the filter can see)
 *   files        open/openat for writing, creating or truncating; creat, rename, mkdir, rmdir, link,
 *                symlink, chmod, chown, truncate, mknod, utime, extended attributes; unlink and unlinkat
 *                fail with EPERM instead (Gmsh removes its scratch file ~/.gmsh-tmp at every open and
 *                ignores the result); openat2 fails with ENOSYS (its flags are in memory the filter cannot
 *                read)
 *   network      socket
 *   processes    kill/tgkill of another process, tkill, ptrace, process_vm_*, pidfd_send_signal,
 *                pidfd_getfd, ioctl TIOCSTI/TIOCLINUX (typing into a terminal)
 *   system       mount and the new mount API, chroot, pivot_root, swap, reboot, modules, kexec, host and
 *                time setting, acct, quotactl, io_uring, bpf, perf_event_open, userfaultfd, unshare, setns,
 *                open_by_handle_at, name_to_handle_at, fanotify_init, keyrings, iopl, ioperm
 * Calls of another architecture's ABI (x32 on x86_64, or a foreign audit arch) kill the process.
 */
#define _GNU_SOURCE /* CLONE_THREAD */
#include "mesh/gmsh_proto.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <sched.h>
#include <stddef.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#if defined(__x86_64__)
#define SANDBOX_ARCH AUDIT_ARCH_X86_64
#elif defined(__aarch64__)
#define SANDBOX_ARCH AUDIT_ARCH_AARCH64
#endif

/* One denied call and what it means for the message. */
typedef struct {
  int nr;
  const char *name;
  int what; /* enum ds_gmsh_denied */
} denied_call;

#define D(call, what) {__NR_##call, #call, what}
static const denied_call DENIED[] = {
    D(execve, DS_GMSH_DENIED_PROGRAM), D(execveat, DS_GMSH_DENIED_PROGRAM),
#ifdef __NR_fork
    D(fork, DS_GMSH_DENIED_PROGRAM),
#endif
#ifdef __NR_vfork
    D(vfork, DS_GMSH_DENIED_PROGRAM),
#endif
#ifdef __NR_creat
    D(creat, DS_GMSH_DENIED_FILE),
#endif
#ifdef __NR_rename
    D(rename, DS_GMSH_DENIED_FILE),
#endif
#ifdef __NR_renameat
    D(renameat, DS_GMSH_DENIED_FILE),
#endif
    D(renameat2, DS_GMSH_DENIED_FILE),
#ifdef __NR_mkdir
    D(mkdir, DS_GMSH_DENIED_FILE),
#endif
    D(mkdirat, DS_GMSH_DENIED_FILE),
#ifdef __NR_rmdir
    D(rmdir, DS_GMSH_DENIED_FILE),
#endif
#ifdef __NR_link
    D(link, DS_GMSH_DENIED_FILE),
#endif
    D(linkat, DS_GMSH_DENIED_FILE),
#ifdef __NR_symlink
    D(symlink, DS_GMSH_DENIED_FILE),
#endif
    D(symlinkat, DS_GMSH_DENIED_FILE),
#ifdef __NR_chmod
    D(chmod, DS_GMSH_DENIED_FILE),
#endif
    D(fchmod, DS_GMSH_DENIED_FILE), D(fchmodat, DS_GMSH_DENIED_FILE),
#ifdef __NR_chown
    D(chown, DS_GMSH_DENIED_FILE),
#endif
#ifdef __NR_lchown
    D(lchown, DS_GMSH_DENIED_FILE),
#endif
    D(fchown, DS_GMSH_DENIED_FILE), D(fchownat, DS_GMSH_DENIED_FILE), D(truncate, DS_GMSH_DENIED_FILE),
#ifdef __NR_mknod
    D(mknod, DS_GMSH_DENIED_FILE),
#endif
    D(mknodat, DS_GMSH_DENIED_FILE),
#ifdef __NR_utime
    D(utime, DS_GMSH_DENIED_FILE),
#endif
#ifdef __NR_utimes
    D(utimes, DS_GMSH_DENIED_FILE),
#endif
#ifdef __NR_futimesat
    D(futimesat, DS_GMSH_DENIED_FILE),
#endif
    D(utimensat, DS_GMSH_DENIED_FILE), D(setxattr, DS_GMSH_DENIED_FILE), D(lsetxattr, DS_GMSH_DENIED_FILE),
    D(fsetxattr, DS_GMSH_DENIED_FILE), D(removexattr, DS_GMSH_DENIED_FILE), D(lremovexattr, DS_GMSH_DENIED_FILE),
    D(fremovexattr, DS_GMSH_DENIED_FILE), D(name_to_handle_at, DS_GMSH_DENIED_FILE),
    D(open_by_handle_at, DS_GMSH_DENIED_FILE), D(socket, DS_GMSH_DENIED_NETWORK), D(tkill, DS_GMSH_DENIED_PROCESS),
    D(ptrace, DS_GMSH_DENIED_PROCESS), D(process_vm_readv, DS_GMSH_DENIED_PROCESS),
    D(process_vm_writev, DS_GMSH_DENIED_PROCESS),
#ifdef __NR_pidfd_send_signal
    D(pidfd_send_signal, DS_GMSH_DENIED_PROCESS),
#endif
#ifdef __NR_pidfd_getfd
    D(pidfd_getfd, DS_GMSH_DENIED_PROCESS),
#endif
    D(mount, DS_GMSH_DENIED_SYSTEM), D(umount2, DS_GMSH_DENIED_SYSTEM),
#ifdef __NR_open_tree
    D(open_tree, DS_GMSH_DENIED_SYSTEM), D(move_mount, DS_GMSH_DENIED_SYSTEM), D(fsopen, DS_GMSH_DENIED_SYSTEM),
    D(fsconfig, DS_GMSH_DENIED_SYSTEM), D(fsmount, DS_GMSH_DENIED_SYSTEM), D(fspick, DS_GMSH_DENIED_SYSTEM),
#endif
#ifdef __NR_mount_setattr
    D(mount_setattr, DS_GMSH_DENIED_SYSTEM),
#endif
    D(chroot, DS_GMSH_DENIED_SYSTEM), D(pivot_root, DS_GMSH_DENIED_SYSTEM), D(swapon, DS_GMSH_DENIED_SYSTEM),
    D(swapoff, DS_GMSH_DENIED_SYSTEM), D(reboot, DS_GMSH_DENIED_SYSTEM), D(init_module, DS_GMSH_DENIED_SYSTEM),
    D(finit_module, DS_GMSH_DENIED_SYSTEM), D(delete_module, DS_GMSH_DENIED_SYSTEM),
    D(kexec_load, DS_GMSH_DENIED_SYSTEM),
#ifdef __NR_kexec_file_load
    D(kexec_file_load, DS_GMSH_DENIED_SYSTEM),
#endif
    D(sethostname, DS_GMSH_DENIED_SYSTEM), D(setdomainname, DS_GMSH_DENIED_SYSTEM),
    D(settimeofday, DS_GMSH_DENIED_SYSTEM), D(clock_settime, DS_GMSH_DENIED_SYSTEM),
    D(clock_adjtime, DS_GMSH_DENIED_SYSTEM), D(adjtimex, DS_GMSH_DENIED_SYSTEM), D(acct, DS_GMSH_DENIED_SYSTEM),
    D(quotactl, DS_GMSH_DENIED_SYSTEM),
#ifdef __NR_io_uring_setup
    D(io_uring_setup, DS_GMSH_DENIED_SYSTEM), D(io_uring_enter, DS_GMSH_DENIED_SYSTEM),
    D(io_uring_register, DS_GMSH_DENIED_SYSTEM),
#endif
    D(bpf, DS_GMSH_DENIED_SYSTEM), D(perf_event_open, DS_GMSH_DENIED_SYSTEM), D(userfaultfd, DS_GMSH_DENIED_SYSTEM),
    D(unshare, DS_GMSH_DENIED_SYSTEM), D(setns, DS_GMSH_DENIED_SYSTEM), D(fanotify_init, DS_GMSH_DENIED_SYSTEM),
    D(add_key, DS_GMSH_DENIED_SYSTEM), D(request_key, DS_GMSH_DENIED_SYSTEM), D(keyctl, DS_GMSH_DENIED_SYSTEM),
#ifdef __NR_iopl
    D(iopl, DS_GMSH_DENIED_SYSTEM),
#endif
#ifdef __NR_ioperm
    D(ioperm, DS_GMSH_DENIED_SYSTEM),
#endif
};
#undef D

/* Calls whose arguments decide (named in messages too). */
static const denied_call CHECKED[] = {
#ifdef __NR_open
    {__NR_open, "open", DS_GMSH_DENIED_FILE},
#endif
    {__NR_openat, "openat", DS_GMSH_DENIED_FILE},
    {__NR_clone, "clone", DS_GMSH_DENIED_PROGRAM},
    {__NR_kill, "kill", DS_GMSH_DENIED_PROCESS},
    {__NR_tgkill, "tgkill", DS_GMSH_DENIED_PROCESS},
    {__NR_ioctl, "ioctl", DS_GMSH_DENIED_PROCESS},
};

int ds_gmsh_denied_lookup(int nr, const char **name)
{
  for (size_t i = 0; i < sizeof DENIED / sizeof DENIED[0]; i++)
    if (DENIED[i].nr == nr) {
      *name = DENIED[i].name;
      return DENIED[i].what;
    }
  for (size_t i = 0; i < sizeof CHECKED / sizeof CHECKED[0]; i++)
    if (CHECKED[i].nr == nr) {
      *name = CHECKED[i].name;
      return CHECKED[i].what;
    }
  *name = "?";
  return DS_GMSH_DENIED_SYSTEM;
}

#define ARG_LO(i) ((unsigned)(offsetof(struct seccomp_data, args) + 8 * (i))) /* low 32 bits (little-endian) */
#define OFF_NR ((unsigned)offsetof(struct seccomp_data, nr))
#define OFF_ARCH ((unsigned)offsetof(struct seccomp_data, arch))

/* The filter being built: at most CAP instructions. */
enum { CAP = 512 };
typedef struct {
  struct sock_filter f[CAP];
  int n, full;
} program;

static void put(program *p, unsigned short code, unsigned k, unsigned char jt, unsigned char jf)
{
  if (p->n == CAP) {
    p->full = 1;
    return;
  }
  struct sock_filter ins = {code, jt, jf, k};
  p->f[p->n++] = ins;
}

static void load(program *p, unsigned off) { put(p, BPF_LD | BPF_W | BPF_ABS, off, 0, 0); }
static void ret(program *p, unsigned v) { put(p, BPF_RET | BPF_K, v, 0, 0); }
static void jeq(program *p, unsigned k, unsigned char jt, unsigned char jf) { put(p, BPF_JMP | BPF_JEQ | BPF_K, k, jt, jf); }
static void jset(program *p, unsigned k, unsigned char jt, unsigned char jf)
{
  put(p, BPF_JMP | BPF_JSET | BPF_K, k, jt, jf);
}

int ds_gmsh_sandbox_install(void)
{
#ifndef SANDBOX_ARCH
  errno = ENOSYS;
  return -1;
#else
  const unsigned pid = (unsigned)getpid();
  const unsigned write_flags = O_WRONLY | O_RDWR | O_CREAT | O_TRUNC;
  program p; /* 4 KiB */
  p.n = p.full = 0;
  load(&p, OFF_ARCH);
  jeq(&p, SANDBOX_ARCH, 1, 0);
  ret(&p, SECCOMP_RET_KILL_PROCESS);
  load(&p, OFF_NR);
#if defined(__x86_64__)
  put(&p, BPF_JMP | BPF_JGE | BPF_K, 0x40000000u /* __X32_SYSCALL_BIT */, 0, 1);
  ret(&p, SECCOMP_RET_KILL_PROCESS);
#endif
  for (size_t i = 0; i < sizeof DENIED / sizeof DENIED[0]; i++) {
    jeq(&p, (unsigned)DENIED[i].nr, 0, 1);
    ret(&p, SECCOMP_RET_TRAP);
  }
  /* Gmsh removes its scratch file ~/.gmsh-tmp whenever it opens a file, ignoring failure: unlink fails
   * quietly (no .geo command deletes a file; a command line that would is stopped at execve) */
#ifdef __NR_unlink
  jeq(&p, __NR_unlink, 0, 1);
  ret(&p, SECCOMP_RET_ERRNO | EPERM);
#endif
  jeq(&p, __NR_unlinkat, 0, 1);
  ret(&p, SECCOMP_RET_ERRNO | EPERM);
#ifdef __NR_clone3
  jeq(&p, __NR_clone3, 0, 1);
  ret(&p, SECCOMP_RET_ERRNO | ENOSYS);
#endif
#ifdef __NR_openat2
  jeq(&p, __NR_openat2, 0, 1);
  ret(&p, SECCOMP_RET_ERRNO | ENOSYS);
#endif
  /* argument checks: each block is "nr == X ? (load the argument; test; TRAP or ALLOW) : next block" */
#ifdef __NR_open
  jeq(&p, __NR_open, 0, 4);
  load(&p, ARG_LO(1));
  jset(&p, write_flags, 0, 1);
  ret(&p, SECCOMP_RET_TRAP);
  ret(&p, SECCOMP_RET_ALLOW);
#endif
  jeq(&p, __NR_openat, 0, 4);
  load(&p, ARG_LO(2));
  jset(&p, write_flags, 0, 1);
  ret(&p, SECCOMP_RET_TRAP);
  ret(&p, SECCOMP_RET_ALLOW);
  jeq(&p, __NR_clone, 0, 4);
  load(&p, ARG_LO(0));
  jset(&p, CLONE_THREAD, 1, 0);
  ret(&p, SECCOMP_RET_TRAP);
  ret(&p, SECCOMP_RET_ALLOW);
  jeq(&p, __NR_kill, 1, 0);
  jeq(&p, __NR_tgkill, 0, 4);
  load(&p, ARG_LO(0));
  jeq(&p, pid, 0, 1);
  ret(&p, SECCOMP_RET_ALLOW);
  ret(&p, SECCOMP_RET_TRAP);
  jeq(&p, __NR_ioctl, 0, 5);
  load(&p, ARG_LO(1));
  jeq(&p, TIOCSTI, 2, 0);
  jeq(&p, TIOCLINUX, 1, 0);
  ret(&p, SECCOMP_RET_ALLOW);
  ret(&p, SECCOMP_RET_TRAP);
  ret(&p, SECCOMP_RET_ALLOW);
  if (p.full) {
    errno = E2BIG;
    return -1;
  }
  struct sock_fprog prog = {.len = (unsigned short)p.n, .filter = p.f};
  if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0)
    return -1;
  return prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &prog, 0, 0) != 0 ? -1 : 0;
#endif
}
