/* The one reader of `name = value` text files: run configuration files
 * (grains run/model FILE), sweep SPEC files and the presets' figure.conf and
 * group specs all go through it, so they share one set of rules:
 *
 *   - A line is `name = value` (split at the first '='; both sides trimmed of
 *     blanks; the value may be empty, the name may not), a `[section]` header,
 *     a comment or blank. '#' starts a comment anywhere on a line unless the
 *     format keeps '#' in its text (comments_whole_line_only: only a line that
 *     starts with '#' is a comment).
 *   - Lines may be of any length (no fixed buffer; the whole file is bounded
 *     by GRAINS_KV_MAX_BYTES).
 *   - Every byte is accounted for: a NUL byte, a control character other than
 *     tab (and CR before a line end), or a byte that is not part of valid UTF-8
 *     is an error naming the file and line.
 *   - A key given twice is an error naming both lines, except the keys a format
 *     lists as repeatable (figure.conf's `panel`).
 *   - Sections: a format lists the section names it knows (others are errors);
 *     in "text" sections (a SPEC's [points]) each line is kept whole.
 *   - Files: only regular files are read. A directory, FIFO, device (/dev/zero)
 *     or socket is refused by fstat before any byte is read (opened with
 *     O_NONBLOCK so that opening a FIFO cannot block), and so is a file larger
 *     than GRAINS_KV_MAX_BYTES.
 *
 * grains_kv_parse works on a buffer of bytes with a length (it need not be
 * NUL-terminated), so it is the entry point for fuzzing. It never reads outside
 * [bytes, bytes + len), allocates what it returns in the doc and nothing else.
 */
#ifndef GRAINS_KEYVALUE_H
#define GRAINS_KEYVALUE_H

#include <stddef.h>

/* Largest file the reader accepts (16 MiB): far above any configuration, and a
 * bound on memory and time for whatever is given as FILE. */
#define GRAINS_KV_MAX_BYTES ((size_t)16 << 20)

typedef enum grains_kv_kind {
    GRAINS_KV_PAIR,    /* name = value */
    GRAINS_KV_TEXT,    /* a whole line of a text section */
    GRAINS_KV_SECTION  /* a [section] header */
} grains_kv_kind;

typedef struct grains_kv_entry {
    grains_kv_kind kind;
    int line;            /* 1-based line number */
    const char *section; /* enclosing section without brackets; "" before the first header */
    const char *key;     /* PAIR: the name; SECTION: the section name; TEXT: NULL */
    const char *value;   /* PAIR: the value (maybe ""); TEXT: the line, comment removed and trimmed */
} grains_kv_entry;

typedef struct grains_kv_options {
    const char *const *sections;      /* NULL-terminated names allowed in [..]; NULL: any name */
    const char *const *text_sections; /* NULL-terminated; lines of these sections are TEXT entries */
    const char *const *repeatable;    /* NULL-terminated keys that may appear more than once */
    int comments_whole_line_only;     /* 1: '#' is a comment only as a line's first byte */
} grains_kv_options;

typedef struct grains_kv_doc {
    grains_kv_entry *entry; /* in file order */
    size_t n;
    char *storage;          /* the strings the entries point into */
} grains_kv_doc;

/* Parse len bytes (name is the file name used in messages; "" or NULL allowed).
 * opt may be NULL (any section, no repeatable key, '#' comments anywhere).
 * Returns 0 with *doc filled (free with grains_kv_free), or -1 with a one-line
 * message "NAME:LINE: ..." in err and *doc empty. */
int grains_kv_parse(const char *bytes, size_t len, const char *name, const grains_kv_options *opt,
                    grains_kv_doc *doc, char *err, size_t errlen);

/* Read a whole regular file of at most GRAINS_KV_MAX_BYTES into a new
 * NUL-terminated buffer (*len bytes before the NUL). Refuses anything that is
 * not a regular file. Returns 0, or -1 with a message naming the file. */
int grains_kv_read_bytes(const char *path, char **bytes, size_t *len, char *err, size_t errlen);

/* grains_kv_read_bytes then grains_kv_parse. */
int grains_kv_read_file(const char *path, const grains_kv_options *opt, grains_kv_doc *doc, char *err,
                        size_t errlen);

void grains_kv_free(grains_kv_doc *doc);

/* The last PAIR entry with this key, or NULL. */
const grains_kv_entry *grains_kv_find(const grains_kv_doc *doc, const char *key);

/* Remove leading and trailing blanks in place; returns the first non-blank. */
char *grains_kv_trim(char *s);

#endif
