/* runtime/shell/problem_shell.h: the shell model as a ds_problem (solve/problem.h). */
#pragma once
#include "shell/model.h"
#include "solve/problem.h"

/* The problem of a set-up model m (borrowed; must outlive p): free with ds_problem_destroy. */
int ds_problem_shell(ds_ctx *ctx, ds_model *m, ds_problem *p);
