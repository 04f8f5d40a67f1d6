#!/usr/bin/python3
"""cases/sector_mpmath.py: independent 50-digit solve of the plane-strain dielectric sector (FORMULATION §8;
coupled field, neo-Hooke, R = 20 mm, a = 10 mm, mu = 1e5 Pa, eps = 4e-11 F/m, normalised field 0.5) with
mpmath, to check `deshell reference sector` (runtime/app/reference.c, long double + GSL) in the thin limit.

Usage:  /usr/bin/python3 cases/sector_mpmath.py [--bin build/deshell] t/R [t/R ...]

Same equations, written independently: r^2 = a^2 + (R^2 - A^2)/omega, lambda = omega r / R,
e = V / (r ln(b/a)), D = mu (lambda^-2 - lambda^2) + eps e^2; traction-free faces int D R/(omega r^2) dR = 0
and zero moment int D R/omega dR = 0, by mpmath.quad (tanh-sinh) and mpmath.findroot. Measured
(2026-12-13): the C reference agrees to 6e-13 (t/R = 1e-3) and 3e-12 (1e-4) in ux_edge_material and
uy_apex_material; at 3e-5 and 1e-5 the C reference fails (see `--bin` output) and this script is the 3D value.
"""
import argparse
import subprocess
import mpmath as mp

mp.mp.dps = 50
R0, MU, EPS, AH = mp.mpf("0.02"), mp.mpf(100000), mp.mpf("4e-11"), mp.mpf("0.01")


def solve(tR):
    t = mp.mpf(tR) * R0
    V = mp.mpf("0.5") * t * mp.sqrt(MU / EPS)
    A, B = R0 - t / 2, R0 + t / 2

    def eqs(a, om):
        L = mp.log(mp.sqrt(a * a + (B * B - A * A) / om) / a)

        def D(Rr):
            r2 = a * a + (Rr * Rr - A * A) / om
            lam2 = om * om * r2 / (Rr * Rr)
            return MU * (1 / lam2 - lam2) + EPS * V * V / (r2 * L * L), r2

        f1 = mp.quad(lambda Rr: Rr / om * D(Rr)[0] / D(Rr)[1], [A, B])
        f2 = mp.quad(lambda Rr: Rr / om * D(Rr)[0], [A, B])
        return f1 * R0 / (MU * t), f2 / (MU * t * R0)

    lam = (mp.mpf(4) / 3) ** mp.mpf("0.25")  # free flat plate at normalised field 0.5
    om0 = mp.mpf("1.0103629711")
    a0 = mp.sqrt((lam ** 2 * R0 ** 2 - om0 * (R0 - A) * (R0 + A)) / om0 ** 2)
    a, om = mp.findroot(eqs, (a0, om0), tol=mp.mpf(10) ** -40, maxsteps=200)
    rm = mp.sqrt(a * a + (R0 * R0 - A * A) / om)
    T0 = mp.asin(AH / R0)
    return om, 2 * (rm * mp.sin(om * T0) - R0 * mp.sin(T0)), R0 * mp.cos(T0) - rm * mp.cos(om * T0) + rm - R0, t, V


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", help="also run `BIN reference sector` and print the relative differences")
    ap.add_argument("tR", nargs="+")
    args = ap.parse_args()
    for tR in args.tR:
        om, ux, uy, t, V = solve(tR)
        line = "t/R %-6s omega %s ux_edge_material %s uy_apex_material %s" % (tR, mp.nstr(om, 17), mp.nstr(ux, 17),
                                                                            mp.nstr(uy, 17))
        if args.bin:
            p = subprocess.run([args.bin, "reference", "sector", "--set", "geometry.t=%s" % mp.nstr(t, 17),
                                "--set", "load.V=%s" % mp.nstr(V, 17)], capture_output=True, text=True)
            if p.returncode:
                line += "  | C reference failed: %s" % p.stderr.strip().splitlines()[0][:120]
            else:
                d = {k.strip(): float(v) for k, v in (l.split(" = ") for l in p.stdout.splitlines() if " = " in l)
                     if k.strip() in ("ux_edge_material", "uy_apex_material", "omega")}
                line += "  | C reference rel. diff: omega %.1e ux %.1e uy %.1e" % (
                    abs(d["omega"] / om - 1), abs(d["ux_edge_material"] / ux - 1), abs(d["uy_apex_material"] / uy - 1))
        print(line, flush=True)


if __name__ == "__main__":
    main()
