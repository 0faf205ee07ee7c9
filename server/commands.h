/* hertzchaind commands: each takes argc/argv starting at its own name and
 * returns the process exit code. */
#ifndef HC_COMMANDS_H
#define HC_COMMANDS_H

#endif
