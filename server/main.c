/* hertzchaind — the hertzchain daemon and its one-shot commands.
 * Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
 *
 * A small static table maps the first argument to a command; adding a
 * command is one line here and one declaration in commands.h. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "hc_config.h"
#include "hertzchain/sim.h"

static int cmd_version(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    printf("hertzchaind %s (%s)\n", HC_VERSION, HC_ENGINE_VERSION);
    return 0;
}

static int cmd_help(int argc, char **argv);

static const struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} commands[] = {
    {"version", cmd_version, "print the version"},
    {"help", cmd_help, "list the commands"},
};

static int cmd_help(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    printf("usage: hertzchaind COMMAND [ARGS]\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        printf("  %-10s %s\n", commands[i].name, commands[i].summary);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        cmd_help(argc, argv);
        return 2;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "hertzchaind: unknown command '%s' (try 'hertzchaind help')\n",
            argv[1]);
    return 2;
}
