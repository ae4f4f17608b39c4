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

#endif
