/* hertzchain — the client's sweep, scene and report commands (cmd_sweep.c).
 *
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 */
#ifndef HC_CLIENT_CMD_SWEEP_H
#define HC_CLIENT_CMD_SWEEP_H

#include <stdbool.h>

#include "client.h"

/* `hertzchain sweep …` (create, show, wait, list, cancel, scenes). */
int hc__cmd_sweep(hc__cli *cli, int argc, char **argv);
/* `hertzchain report SCENE…`. */
int hc__cmd_report(hc__cli *cli, int argc, char **argv);
/* `hertzchain submit --scene NAME [--replicas K] [--wait]`: cmd_submit.c
 * hands over when hc__argv_wants_scene(argc, argv). */
int hc__cmd_submit_scene(hc__cli *cli, int argc, char **argv);
bool hc__argv_wants_scene(int argc, char **argv);

extern const char hc__usage_sweep[], hc__usage_report[];

#endif
