/* regd --help (help.c). */
#ifndef REGD_HELP_H
#define REGD_HELP_H

/** Print the manual (synopsis, options, configuration, signals, files, exit status). */
void regd_print_help(void);

#endif /* REGD_HELP_H */
