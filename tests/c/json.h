/* A small JSON reader for the conformance vectors: the whole text parsed into a tree of values
 * (malloc'd, freed with json_free). Numbers are read by strtod, which rounds correctly, so the
 * shortest round-trip decimals the writer prints come back as the same doubles. */
#ifndef CLAVEL_TEST_JSON_H
#define CLAVEL_TEST_JSON_H

#include <stddef.h>

enum json_kind { JSON_NULL, JSON_BOOL, JSON_NUMBER, JSON_STRING, JSON_ARRAY, JSON_OBJECT };

struct json {
    enum json_kind kind;
    double number;          /* JSON_NUMBER; JSON_BOOL: 0 or 1 */
    char *string;           /* JSON_STRING (NUL-terminated, escapes decoded) */
    size_t len;             /* JSON_ARRAY, JSON_OBJECT: the number of items */
    struct json *items;     /* JSON_ARRAY, JSON_OBJECT: the values */
    char **keys;            /* JSON_OBJECT: the keys */
};

/* Parses text; NULL with a message in err (size errlen) on a syntax error. */
struct json *json_parse(const char *text, char *err, size_t errlen);
void json_free(struct json *v);

/* The member key of an object, or NULL. */
const struct json *json_get(const struct json *obj, const char *key);
/* Item i of an array, or NULL. */
const struct json *json_at(const struct json *arr, size_t i);

#endif
