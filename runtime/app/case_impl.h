/* runtime/app/case_impl.h: the loaded scene (struct ds_case) shared by the scene parser (case.c), the key
 * table (keys.c), the monitors (monitors.c), the shell's field output (fields.c) and the run driver
 * (run.c). Internal to runtime/app/.
 */
#pragma once
#include "app/case.h"
#include "mesh/mesh.h"
#include "shell/model.h"
#include "solid/solid.h"
#include "io/output.h"
#include "solve/solve.h"
#include "solve/transient.h"

#define MAXMON 32
#define MAXSEC 64
#define MAXSTAGE 4

enum stage_group { STAGE_PRESTRETCH = 0, STAGE_GRAVITY = 1, STAGE_FORCES = 2, STAGE_VOLTAGE = 3 };
extern const char *const ds_case_stage_names[]; /* by enum stage_group, NULL-terminated */

/* The load function lambda(t) of a transient run ([time] load, app/timecase.c). */
enum ds_time_fn_kind { DS_TFN_STEP = 0, DS_TFN_RAMP = 1, DS_TFN_SINE = 2, DS_TFN_TABLE = 3 };
typedef struct ds_time_fn {
  int kind;                    /* enum ds_time_fn_kind */
  double level;                /* step and ramp: the level reached */
  double ramp;                 /* ramp: its duration [s] */
  double frequency, amplitude, offset; /* sine: offset + amplitude sin(2 pi frequency t) */
  int n;                       /* table: rows (t, lambda), linear between them, constant outside */
  double *t, *v;
} ds_time_fn;

typedef struct monitor {
  char name[64];
  int type; /* 0 point, 1 edge mean, 2 edge max */
  const ds_mesh_label *label;
  double point[3];
  int comp;
  double scale, offset;
} monitor;

struct ds_case {
  ds_ctx *ctx;
  ds_params *p;
  char *path;
  ds_mesh *mesh;
  ds_model *model;
  ds_solid *solid;     /* model.solid = 3d: the 3D counterpart that ds_case_run solves instead */
  ds_problem prob;     /* what ds_case_run solves: the shell model or the 3D counterpart */
  ds_thick_opts topt;
  double prm[8];
  char law[32];
  ds_prestretch pre;
  int has_pre;
  ds_solver_opts sopt;
  int nmon;
  monitor mon[MAXMON];
  double Vmax;
  int layers;          /* model.layers (3d) */
  int every;
  int checkpoint;      /* write restart.bin after every step */
  int stop_mon;        /* monitor index of the stop condition, -1 if none */
  int stop_critical;   /* the stop_critical-th located critical point completes the path (0: off) */
  double stop_value;
  double t;
  /* load stages (load.stages); nstage = 0: all loads in one path */
  int nstage;
  int stage_group[MAXSTAGE];   /* enum stage_group */
  int stage_steps[MAXSTAGE];
  int npend;                   /* loads of the later stages, added when their stage starts */
  ds_load pend[MAXSEC + 1];
  int pend_group[MAXSEC + 1];
  int nvpend;                  /* voltages of the voltage stage (region NULL: all elements) */
  const ds_mesh_label *vpend_reg[MAXSEC + 1];
  double vpend_V[MAXSEC + 1];
  /* time (app/timecase.c): viscous branches, and the time integration of solver.method = transient */
  ds_visco_opts visco;
  int transient;               /* solver.method = transient */
  ds_transient_opts tropt;     /* [time] */
  ds_time_fn tfn;              /* time.load */
  int inertia;                 /* time.inertia */
  int init_static;             /* time.initial = static: the equilibrium at init_level before the time steps */
  double init_level;
};
/* distinct NAMEs of sections "prefix.NAME" in insertion order (at most nmax) */
int ds_case_sections(const ds_params *p, const char *prefix, char names[][64], int nmax);
/* Re-raise the recorded error (status rc) as an error about key `name` (case file, line and key). */
int ds_case_reraise(ds_case *c, const char *name, int rc);
/* The edge or element label named by key (dim DS_MESH_EDGES / DS_MESH_ELEMENTS). */
int ds_case_need_label(ds_case *c, const char *key, int dim, const ds_mesh_label **out);
/* Three numbers of a list key. */
int ds_case_get3(ds_case *c, const char *key, double *v);
/* A point key acts at the nearest node: reject points off the surface. */
int ds_case_check_point(ds_case *c, const char *key, const double x[3]);

/* The [viscous.*] branches and time.internal into c->visco; the [time] section into c->tropt, c->tfn, ... (and the
 * model's mass with time.inertia); rejects [time] keys without solver.method = transient (app/timecase.c). */
int ds_case_load_visco(ds_case *c);
int ds_case_load_time(ds_case *c);
/* lambda(t) of c->tfn (ds_load_fn, solve/transient.h). */
double ds_case_time_load(const void *c, double t, double *next_break);

/* [monitor.*] sections into c->mon (monitors.c). */
int ds_case_load_monitors(ds_case *c);
/* The monitors at the current state, offset + scale * value: v[nmon]. */
int ds_case_eval_monitors(ds_case *c, double *v);

/* The unit of each monitor's history column into units[nmon] (pointing into buf or static text): the
 * quantity's unit (m for a displacement component, 1 for the thickness stretch) counted in 1/scale of it;
 * NULL for scale 0. */
void ds_case_monitor_units(const ds_case *c, char (*buf)[32], const char **units);
