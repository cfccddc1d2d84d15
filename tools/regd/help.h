/* regd --help (help.c). */
#ifndef REGD_HELP_H
#define REGD_HELP_H

#include <stdio.h>

/** Print the manual (synopsis, options, configuration, signals, files, exit status). */
void regd_print_help(void);

/** The configuration keys generated from the core's parameter table:
 *  [pairing] and estimator key lists, then every parameter with what it
 *  applies to and its domain. Part of regd_print_help. */
void regd_print_help_config(FILE *fp);

#endif /* REGD_HELP_H */
