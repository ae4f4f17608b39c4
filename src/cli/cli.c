/* Helpers shared by the subcommands' argument parsing. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "grains/util.h"

const char *grains_cli_value(const char *cmd, int argc, char **argv, int *i)
{
    if (*i + 1 >= argc || !strncmp(argv[*i + 1], "--", 2)) {
        grains_print_line(stderr, "grains %s: %s needs a value%s%s%s", cmd, argv[*i],
                *i + 1 < argc ? " (got the option '" : "", *i + 1 < argc ? argv[*i + 1] : "",
                *i + 1 < argc ? "')" : "");
        return NULL;
    }
    return argv[++*i];
}
