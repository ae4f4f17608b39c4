/* The grains command-line tool: one function per subcommand.
 * Each returns the process exit status: 0 success, 2 bad input (a one-line
 * message naming the problem has been printed, nothing written), 1 a failure
 * while running. */
#ifndef GRAINS_CLI_H
#define GRAINS_CLI_H

int grains_cmd_run(int argc, char **argv);
int grains_cmd_resume(int argc, char **argv);
int grains_cmd_model(int argc, char **argv);
int grains_cmd_analyze(int argc, char **argv);
int grains_cmd_reproduce(int argc, char **argv);
int grains_cmd_sweep(int argc, char **argv);
int grains_cmd_movie(int argc, char **argv);

/* The value of the option argv[*i]: argv[*i + 1], and *i moves onto it. NULL, with
 * "grains CMD: OPTION needs a value" printed, when there is none or the next argument
 * is itself an option (starts with "--"): `--out --quiet` must not make a folder named
 * --quiet. A value that really starts with "--" can be given as ./--name. */
const char *grains_cli_value(const char *cmd, int argc, char **argv, int *i);

#endif
