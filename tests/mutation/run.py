#!/usr/bin/python3
"""tests/mutation/run.py: the mutation check. Builds variants of deshell with injected faults
(tests/mutation/mutants.txt) and shows that the test suite fails for every one.

    /usr/bin/python3 tests/mutation/run.py [--only NAME,...] [--work DIR] [--src DIR] [--keep]

The source tree (--src, default the repository holding this script; tracked and untracked files, not
the ignored ones) is copied to WORK/tree (default WORK = SRC/build-mutation), configured in
WORK/tree/build (Release) and built once. Then for each mutant in turn: its one-line change is applied
to the copy (the checked-out tree is never touched), the build recompiles the changed file (ccache, when
installed, serves every other object, and the reverted file of the previous mutant, from its cache; the
copy's build has the layout of SRC/build, so the objects of a normal build are hits), the tests named in
the mutant's kill line run first and, if none fails, the whole default suite without t290 (the
regeneration test compares generated/ with derive/ and would flag any kernel mutant for the wrong
reason) with --stop-on-failure; then the change is reverted. A test that fails or times out kills the
mutant. Before the mutants, the kill-line tests run on the unmutated copy: they must pass.

Prints a table (mutant, killed, by which test, seconds) and exits 1 if a mutant survives, 2 on an error
of the check itself (a mutant that no longer applies, a build failure, a failing baseline).
"""
import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def parse_mutants(path):
    muts, cur = [], None
    with open(path) as f:
        for ln, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if line.startswith("#") or not line.strip():
                continue
            if line.startswith("== "):
                cur = {"name": line[3:].strip(), "line": ln}
                muts.append(cur)
                continue
            key, sep, val = line.partition(": ")
            if cur is None or not sep or key not in ("file", "kill", "what", "find", "replace"):
                raise SystemExit(f"{path}:{ln}: expected 'KEY: value' (file, kill, what, find, replace)")
            cur[key] = val
    for m in muts:
        for k in ("file", "kill", "what", "find", "replace"):
            if k not in m:
                raise SystemExit(f"{path}:{m['line']}: mutant {m['name']} has no '{k}:' line")
        m["kill"] = m["kill"].split()
    return muts


def log(msg):
    print(msg, flush=True)


def run(cmd, cwd=None, env=None, timeout=None, logfile=None):
    """run cmd (its own process group, killed whole on timeout); returns (status, output, timed_out)"""
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         start_new_session=True)
    try:
        out, _ = p.communicate(timeout=timeout)
        to = False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, _ = p.communicate()
        to = True
    if logfile:
        with open(logfile, "a") as f:
            f.write("$ " + " ".join(cmd) + "\n" + out + "\n")
    return p.returncode, out, to


def source_files(src):
    """tracked and untracked (not ignored) files of the git work tree src"""
    r = subprocess.run(["git", "-C", src, "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                       capture_output=True, check=True)
    return [f for f in r.stdout.decode().split("\0") if f]


def copy_tree(src, dst):
    if os.path.isdir(dst):
        shutil.rmtree(dst)
    for rel in source_files(src):
        s, d = os.path.join(src, rel), os.path.join(dst, rel)
        if not os.path.isfile(s):  # deleted but still in the index
            continue
        os.makedirs(os.path.dirname(d), exist_ok=True)
        shutil.copy2(s, d)


def failed_tests(out):
    """names of the tests ctest reports as failed (or timed out)"""
    return re.findall(r"Test +#\d+: (\S+) \.*\s*(?:\*\*\*)?(?:Failed|Timeout|Exception|Not Run|\*\*\*Failed)", out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--src", default=os.path.dirname(os.path.dirname(HERE)))
    ap.add_argument("--work", default=None)
    ap.add_argument("--mutants", default=os.path.join(HERE, "mutants.txt"))
    ap.add_argument("--only", default="", help="comma-separated mutant names")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=int, default=900, help="seconds for one ctest run")
    ap.add_argument("--keep", action="store_true", help="keep WORK/tree")
    a = ap.parse_args()
    src = os.path.abspath(a.src)
    work = os.path.abspath(a.work or os.path.join(src, "build-mutation"))
    tree, build = os.path.join(work, "tree"), os.path.join(work, "tree", "build")
    muts = parse_mutants(a.mutants)
    if a.only:
        want = set(a.only.split(","))
        unknown = want - {m["name"] for m in muts}
        if unknown:
            raise SystemExit(f"unknown mutants: {', '.join(sorted(unknown))}")
        muts = [m for m in muts if m["name"] in want]
    os.makedirs(work, exist_ok=True)
    blog = os.path.join(work, "build.log")
    open(blog, "w").close()
    env = dict(os.environ)
    launcher = []
    if shutil.which("ccache"):
        # paths below the common parent of the source and the copy are hashed relative to the build
        # folder, so the copy's objects are those of SRC/build
        env["CCACHE_BASEDIR"] = os.path.commonpath([src, work])
        env["CCACHE_NOHASHDIR"] = "1"
        launcher = ["-DCMAKE_C_COMPILER_LAUNCHER=ccache"]
    t0 = time.time()
    log(f"mutation check: {len(muts)} mutants of {src}; copy and build in {work}")
    copy_tree(src, tree)
    py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    rc, out, _ = run(["cmake", "-S", tree, "-B", build, "-DCMAKE_BUILD_TYPE=Release", f"-DPython3_EXECUTABLE={py}"]
                     + launcher, env=env, logfile=blog)
    if rc:
        log(out[-3000:])
        log("error: configure failed")
        return 2
    rc, out, _ = run(["cmake", "--build", build, "-j", str(a.jobs)], env=env, logfile=blog)
    if rc:
        log(out[-3000:])
        log("error: the unmutated copy does not build")
        return 2
    log(f"baseline built in {time.time() - t0:.0f} s")
    ctest = ["ctest", "--test-dir", build, "--output-on-failure", "-j", str(a.jobs)]
    kill_union = sorted({t for m in muts for t in m["kill"]})
    t1 = time.time()
    rc, out, to = run(ctest + ["-R", "^(" + "|".join(kill_union) + ")$"], env=env, timeout=a.timeout)
    nrun = len(re.findall(r"Test +#\d+:", out))
    if rc or to or nrun != len(kill_union):
        log(out[-4000:])
        log(f"error: the kill-line tests do not pass on the unmutated copy ({nrun} of {len(kill_union)} ran)")
        return 2
    log(f"baseline: {', '.join(kill_union)} pass ({time.time() - t1:.0f} s)")

    rows = []
    for m in muts:
        ts = time.time()
        path = os.path.join(tree, m["file"])
        with open(path) as f:
            orig = f.read()
        n = orig.count(m["find"] + "\n")
        if n != 1:
            log(f"error: {m['name']}: the find line occurs {n} times in {m['file']} (the mutant must be updated)")
            rows.append((m["name"], "error", "find line not unique" if n else "find line not found", 0.0))
            continue
        with open(path, "w") as f:
            f.write(orig.replace(m["find"] + "\n", m["replace"] + "\n"))
        killed, by = None, ""
        try:
            # build what the kill-line tests need first (C tests are targets of their own name; the shell
            # tests run the deshell binary)
            targets = ["deshell"] + [t for t in m["kill"] if os.path.exists(os.path.join(tree, "tests", t + ".c"))]
            rc, out, _ = run(["cmake", "--build", build, "-j", str(a.jobs), "--target"] + targets, env=env,
                             logfile=blog)
            if rc:
                killed, by = "error", "build failed (see build.log)"
            else:
                rc, out, to = run(ctest + ["-R", "^(" + "|".join(m["kill"]) + ")$"], env=env, timeout=a.timeout)
                f = failed_tests(out)
                if to:
                    killed, by = "yes", "timeout of " + ",".join(m["kill"])
                elif rc or f:
                    killed, by = "yes", ",".join(f) or "ctest status %d" % rc
            if killed is None:
                rc, out, _ = run(["cmake", "--build", build, "-j", str(a.jobs)], env=env, logfile=blog)
                if rc:
                    killed, by = "error", "build failed (see build.log)"
                else:
                    rc, out, to = run(ctest + ["-E", "^t290_regenerate$", "--stop-on-failure"], env=env,
                                      timeout=a.timeout)
                    f = failed_tests(out)
                    if to:
                        killed, by = "yes", "timeout of the suite"
                    elif rc or f:
                        killed, by = "yes", ",".join(f) + " (not a kill-line test)"
                    else:
                        killed, by = "NO", "survives the default suite"
        finally:
            with open(path, "w") as f:
                f.write(orig)
        rows.append((m["name"], killed, by, time.time() - ts))
        log(f"{m['name']:28s} killed {killed:5s} by {by} ({time.time() - ts:.0f} s)")
    total = time.time() - t0
    if a.keep:  # a kept copy is left built unmutated
        run(["cmake", "--build", build, "-j", str(a.jobs)], env=env, logfile=blog)
    w = max(len(r[0]) for r in rows) if rows else 6
    print()
    print(f"{'mutant':{w}s}  killed  {'seconds':>7s}  by")
    for r in rows:
        print(f"{r[0]:{w}s}  {r[1]:6s}  {r[3]:7.0f}  {r[2]}")
    print(f"\n{sum(r[1] == 'yes' for r in rows)} of {len(rows)} mutants killed; {total:.0f} s in all "
          f"({os.cpu_count()} cores, load {os.getloadavg()[0]:.1f})")
    what = {m["name"]: m["what"] for m in muts}
    for r in rows:
        if r[1] != "yes":
            print(f"  {r[0]}: {what[r[0]]}: {r[2]}")
    if not a.keep:
        shutil.rmtree(tree, ignore_errors=True)
    if any(r[1] == "error" for r in rows):
        return 2
    return 1 if any(r[1] != "yes" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
