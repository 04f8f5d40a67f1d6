"""deshell/__main__.py: `python3 -m deshell`, the package's commands.

    python3 -m deshell plot OUT X Y [Y...] [-o FILE]   history columns of the run in OUT: Y over X
    python3 -m deshell run CASE [--set section.key=value]... [--out DIR]
    python3 -m deshell columns OUT                      the history columns of OUT with their units

`plot` shows the figure when there is a display, else (or with -o) writes it to a PNG file (default
OUT/<Y>-<X>.png) and prints its path. Errors print "deshell: error: <message>" and exit with 2 (bad input),
3 (the solver gave up) or 1, as `deshell` does.
"""
import argparse
import os
import sys

import deshell


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m deshell", description="deshell from Python")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("plot", help="plot history columns of a run: Y over X")
    p.add_argument("out", help="output folder of a run")
    p.add_argument("x", help="column on the horizontal axis (e.g. V, lambda)")
    p.add_argument("y", nargs="+", help="column(s) on the vertical axis (e.g. ux_edge)")
    p.add_argument("-o", "--output", help="write the figure to this file (PNG, PDF, SVG, ...)")
    r = sub.add_parser("run", help="run a scene in this process")
    r.add_argument("case")
    r.add_argument("--set", action="append", default=[], metavar="section.key=value")
    r.add_argument("--out", default="out")
    c = sub.add_parser("columns", help="list the history columns of a run")
    c.add_argument("out")
    a = ap.parse_args(argv)
    try:
        if a.cmd == "plot":
            show = a.output is None and bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
            if not show and a.output is None:
                a.output = os.path.join(a.out, "%s-%s.png" % ("_".join(a.y), a.x))
            if not show:
                deshell._lib.require("matplotlib").use("Agg")
            ax = deshell.plot(a.out, a.x, a.y, file=a.output)
            if show:
                import matplotlib.pyplot as plt

                plt.show()
            else:
                print(a.output)
            del ax
        elif a.cmd == "run":
            res = deshell.run(a.case, set=a.set, out=a.out, verbosity=2)
            print(res)
        else:
            res = deshell.load(a.out)
            units = res.units
            for name in res.columns:
                print("%-16s %s" % (name, units.get(name, "")))
    except ImportError as e:
        print("python3 -m deshell: %s" % e, file=sys.stderr)
        return 1
    except deshell.InputError as e:
        print("deshell: error: %s" % e.message, file=sys.stderr)
        return 2
    except deshell.SolverError as e:
        print("deshell: error: %s" % e.message, file=sys.stderr)
        return 3
    except KeyError as e:
        print("deshell: error: %s" % e.args[0], file=sys.stderr)
        return 2
    except deshell.Error as e:
        print("deshell: error: %s" % e.message, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
