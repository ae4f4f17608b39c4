/* The one `name = value` reader (rules in include/grains/keyvalue.h). */
#include "grains/keyvalue.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

char *grains_kv_trim(char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r') ++s;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r')) --e;
    *e = '\0';
    return s;
}

static int listed(const char *const *list, const char *name)
{
    if (!list) return 0;
    for (; *list; ++list)
        if (!strcmp(*list, name)) return 1;
    return 0;
}

static const char *display_name(const char *name) { return name && *name ? name : "<text>"; }

/* Length of the UTF-8 sequence starting at p (at most n bytes available), or 0
 * if it is not valid UTF-8 (overlong forms, surrogates and code points above
 * U+10FFFF are invalid: RFC 3629, section 4). */
static size_t utf8_length(const unsigned char *p, size_t n)
{
    unsigned char c = p[0];
    if (c < 0x80) return 1;
    size_t len;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) len = 2;
    else if (c == 0xE0) { len = 3; lo = 0xA0; }
    else if (c >= 0xE1 && c <= 0xEC) len = 3;
    else if (c == 0xED) { len = 3; hi = 0x9F; }
    else if (c >= 0xEE && c <= 0xEF) len = 3;
    else if (c == 0xF0) { len = 4; lo = 0x90; }
    else if (c >= 0xF1 && c <= 0xF3) len = 4;
    else if (c == 0xF4) { len = 4; hi = 0x8F; }
    else return 0;
    if (n < len) return 0;
    if (p[1] < lo || p[1] > hi) return 0;
    for (size_t k = 2; k < len; ++k)
        if (p[k] < 0x80 || p[k] > 0xBF) return 0;
    return len;
}

/* Every byte must be text: valid UTF-8, no NUL, no control character except
 * tab, line feed, and carriage return right before a line feed or the end. */
static int check_bytes(const unsigned char *b, size_t len, const char *name, char *err, size_t errlen)
{
    int line = 1;
    for (size_t i = 0; i < len;) {
        unsigned char c = b[i];
        if (c == '\n') { ++line; ++i; continue; }
        if (c == '\0') {
            snprintf(err, errlen, "%s:%d: NUL byte at offset %zu (not a text file)", display_name(name), line, i);
            return -1;
        }
        if (c == '\r' && (i + 1 == len || b[i + 1] == '\n')) { ++i; continue; }
        if ((c < 0x20 && c != '\t') || c == 0x7F) {
            snprintf(err, errlen, "%s:%d: control character 0x%02x at offset %zu", display_name(name), line, c, i);
            return -1;
        }
        size_t n = utf8_length(b + i, len - i);
        if (n == 0) {
            snprintf(err, errlen, "%s:%d: byte 0x%02x at offset %zu is not valid UTF-8", display_name(name), line, c,
                     i);
            return -1;
        }
        i += n;
    }
    return 0;
}

typedef struct key_ref {
    const char *key;
    int line;
} key_ref;

static int compare_keys(const void *a, const void *b)
{
    const key_ref *x = a, *y = b;
    int c = strcmp(x->key, y->key);
    return c ? c : (x->line > y->line) - (x->line < y->line);
}

/* Duplicate keys, found by sorting (a file may have millions of lines). */
static int check_duplicates(const grains_kv_doc *doc, const char *name, const grains_kv_options *opt, char *err,
                            size_t errlen)
{
    size_t n = 0;
    for (size_t k = 0; k < doc->n; ++k) n += doc->entry[k].kind == GRAINS_KV_PAIR;
    if (n < 2) return 0;
    key_ref *refs = malloc(n * sizeof *refs);
    if (!refs) {
        snprintf(err, errlen, "%s: out of memory", display_name(name));
        return -1;
    }
    size_t m = 0;
    for (size_t k = 0; k < doc->n; ++k)
        if (doc->entry[k].kind == GRAINS_KV_PAIR && !listed(opt ? opt->repeatable : NULL, doc->entry[k].key))
            refs[m++] = (key_ref){doc->entry[k].key, doc->entry[k].line};
    qsort(refs, m, sizeof *refs, compare_keys);
    int rc = 0;
    int first_line = 0;
    const char *first_key = NULL;
    /* report the duplicate that comes first in the file */
    for (size_t k = 1; k < m; ++k)
        if (!strcmp(refs[k].key, refs[k - 1].key) && (!first_key || refs[k].line < first_line)) {
            size_t j = k - 1;
            while (j > 0 && !strcmp(refs[j - 1].key, refs[k].key)) --j;
            first_key = refs[k].key;
            first_line = refs[k].line;
            snprintf(err, errlen, "%s:%d: '%s' is already set at line %d (a key may be given once)",
                     display_name(name), refs[k].line, refs[k].key, refs[j].line);
            rc = -1;
        }
    free(refs);
    return rc;
}

static int push_entry(grains_kv_doc *doc, size_t *cap, grains_kv_entry e)
{
    if (doc->n == *cap) {
        size_t c = *cap ? 2 * *cap : 32;
        grains_kv_entry *bigger = realloc(doc->entry, c * sizeof *bigger);
        if (!bigger) return -1;
        doc->entry = bigger;
        *cap = c;
    }
    doc->entry[doc->n++] = e;
    return 0;
}

int grains_kv_parse(const char *bytes, size_t len, const char *name, const grains_kv_options *opt,
                    grains_kv_doc *doc, char *err, size_t errlen)
{
    memset(doc, 0, sizeof *doc);
    if (len > GRAINS_KV_MAX_BYTES) {
        snprintf(err, errlen, "%s: larger than %zu bytes", display_name(name), GRAINS_KV_MAX_BYTES);
        return -1;
    }
    if (check_bytes((const unsigned char *)bytes, len, name, err, errlen)) return -1;
    if (!(doc->storage = malloc(len + 1))) {
        snprintf(err, errlen, "%s: out of memory", display_name(name));
        return -1;
    }
    if (len) memcpy(doc->storage, bytes, len);
    doc->storage[len] = '\0';
    size_t cap = 0;
    const char *section = "";
    int in_text = listed(opt ? opt->text_sections : NULL, "");
    char *p = doc->storage, *end = doc->storage + len;
    for (int line = 1; p < end; ++line) {
        char *nl = memchr(p, '\n', (size_t)(end - p));
        if (nl) *nl = '\0';
        char *next = nl ? nl + 1 : end;
        char *text = p;
        p = next;
        if (opt && opt->comments_whole_line_only) {
            if (text[0] == '#') continue;
        } else {
            char *hash = strchr(text, '#');
            if (hash) *hash = '\0';
        }
        text = grains_kv_trim(text);
        if (*text == '\0') continue;
        grains_kv_entry e = {GRAINS_KV_PAIR, line, section, NULL, NULL};
        if (*text == '[') {
            size_t n = strlen(text);
            if (text[n - 1] != ']') {
                snprintf(err, errlen, "%s:%d: malformed section header '%.80s'", display_name(name), line, text);
                goto fail;
            }
            text[n - 1] = '\0';
            char *sec = grains_kv_trim(text + 1);
            if (opt && opt->sections && !listed(opt->sections, sec)) {
                snprintf(err, errlen, "%s:%d: unknown section '[%.80s]'", display_name(name), line, sec);
                goto fail;
            }
            section = sec;
            in_text = listed(opt ? opt->text_sections : NULL, sec);
            e.kind = GRAINS_KV_SECTION;
            e.section = e.key = sec;
        } else if (in_text) {
            e.kind = GRAINS_KV_TEXT;
            e.value = text;
        } else {
            char *eq = strchr(text, '=');
            if (!eq) {
                snprintf(err, errlen, "%s:%d: expected 'name = value', got '%.80s'", display_name(name), line, text);
                goto fail;
            }
            *eq = '\0';
            e.key = grains_kv_trim(text);
            e.value = grains_kv_trim(eq + 1);
            if (*e.key == '\0') {
                snprintf(err, errlen, "%s:%d: missing parameter name before '='", display_name(name), line);
                goto fail;
            }
        }
        if (push_entry(doc, &cap, e)) {
            snprintf(err, errlen, "%s: out of memory", display_name(name));
            goto fail;
        }
    }
    if (check_duplicates(doc, name, opt, err, errlen)) goto fail;
    return 0;
fail:
    grains_kv_free(doc);
    return -1;
}

static const char *file_kind(mode_t mode)
{
    if (S_ISDIR(mode)) return "a directory";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    return "not a regular file";
}

int grains_kv_read_bytes(const char *path, char **bytes, size_t *len, char *err, size_t errlen)
{
    *bytes = NULL;
    *len = 0;
    /* O_NONBLOCK: opening a FIFO without a writer must not wait; fstat then refuses it */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC), e = 0;
    if (fd < 0) {
        e = errno;
        snprintf(err, errlen, "cannot open '%s': %s", path, strerror(e));
        errno = e;
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        e = errno;
        snprintf(err, errlen, "cannot stat '%s': %s", path, strerror(e));
        close(fd);
        errno = e;
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "'%s' is %s, not a regular file", path, file_kind(st.st_mode));
        close(fd);
        errno = 0;
        return -1;
    }
    if ((uintmax_t)st.st_size > GRAINS_KV_MAX_BYTES) {
        snprintf(err, errlen, "'%s' is larger than %zu bytes", path, GRAINS_KV_MAX_BYTES);
        close(fd);
        errno = 0;
        return -1;
    }
    /* read until the end even if the file grew since fstat, but never past the bound */
    size_t cap = (size_t)st.st_size + 1, used = 0;
    char *buf = malloc(cap + 1);
    if (!buf) {
        snprintf(err, errlen, "'%s': out of memory", path);
        close(fd);
        errno = ENOMEM;
        return -1;
    }
    for (;;) {
        if (used == cap) {
            if (cap > GRAINS_KV_MAX_BYTES) {
                snprintf(err, errlen, "'%s' is larger than %zu bytes", path, GRAINS_KV_MAX_BYTES);
                goto fail;
            }
            size_t c = 2 * cap;
            char *bigger = realloc(buf, c + 1);
            if (!bigger) {
                snprintf(err, errlen, "'%s': out of memory", path);
                e = ENOMEM;
                goto fail;
            }
            buf = bigger;
            cap = c;
        }
        ssize_t got = read(fd, buf + used, cap - used);
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) {
            e = errno;
            snprintf(err, errlen, "cannot read '%s': %s", path, strerror(e));
            goto fail;
        }
        if (got == 0) break;
        used += (size_t)got;
    }
    if (used > GRAINS_KV_MAX_BYTES) {
        snprintf(err, errlen, "'%s' is larger than %zu bytes", path, GRAINS_KV_MAX_BYTES);
        goto fail;
    }
    close(fd);
    buf[used] = '\0';
    *bytes = buf;
    *len = used;
    return 0;
fail:
    free(buf);
    close(fd);
    errno = e; /* 0: the file itself is at fault */
    return -1;
}

int grains_kv_read_file(const char *path, const grains_kv_options *opt, grains_kv_doc *doc, char *err,
                        size_t errlen)
{
    memset(doc, 0, sizeof *doc);
    char *bytes;
    size_t len;
    if (grains_kv_read_bytes(path, &bytes, &len, err, errlen)) return -1;
    int rc = grains_kv_parse(bytes, len, path, opt, doc, err, errlen);
    free(bytes);
    return rc;
}

void grains_kv_free(grains_kv_doc *doc)
{
    free(doc->entry);
    free(doc->storage);
    memset(doc, 0, sizeof *doc);
}

const grains_kv_entry *grains_kv_find(const grains_kv_doc *doc, const char *key)
{
    const grains_kv_entry *found = NULL;
    for (size_t k = 0; k < doc->n; ++k)
        if (doc->entry[k].kind == GRAINS_KV_PAIR && !strcmp(doc->entry[k].key, key)) found = &doc->entry[k];
    return found;
}
