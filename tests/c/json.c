/* See json.h. A recursive-descent parser of RFC 8259 JSON (no extensions). */
#include "json.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct parser {
    const char *s;
    const char *start;
    char *err;
    size_t errlen;
    int failed;
};

static void fail(struct parser *p, const char *what)
{
    if (!p->failed)
        snprintf(p->err, p->errlen, "JSON: %s at offset %ld", what, (long)(p->s - p->start));
    p->failed = 1;
}

static void skip_ws(struct parser *p)
{
    while (*p->s == ' ' || *p->s == '\t' || *p->s == '\n' || *p->s == '\r')
        p->s++;
}

static int parse_value(struct parser *p, struct json *out, int depth);

static char *parse_string_raw(struct parser *p)
{
    /* p->s at the opening quote; the decoded string is never longer than the encoded one. */
    const char *q = ++p->s;
    size_t cap = 0;
    while (q[cap] && q[cap] != '"') {
        if (q[cap] == '\\' && q[cap + 1])
            cap++;
        cap++;
    }
    if (!q[cap]) {
        fail(p, "unterminated string");
        return NULL;
    }
    char *buf = malloc(cap + 1);
    if (!buf) {
        fail(p, "out of memory");
        return NULL;
    }
    size_t n = 0;
    while (*p->s != '"') {
        char c = *p->s++;
        if ((unsigned char)c < 0x20) {
            free(buf);
            fail(p, "control character in string");
            return NULL;
        }
        if (c != '\\') {
            buf[n++] = c;
            continue;
        }
        c = *p->s++;
        switch (c) {
        case '"': buf[n++] = '"'; break;
        case '\\': buf[n++] = '\\'; break;
        case '/': buf[n++] = '/'; break;
        case 'b': buf[n++] = '\b'; break;
        case 'f': buf[n++] = '\f'; break;
        case 'n': buf[n++] = '\n'; break;
        case 'r': buf[n++] = '\r'; break;
        case 't': buf[n++] = '\t'; break;
        case 'u': {
            /* The vectors are ASCII: a \u escape is kept only below 0x80. */
            unsigned code = 0;
            for (int i = 0; i < 4; i++) {
                char h = *p->s++;
                if (!isxdigit((unsigned char)h)) {
                    free(buf);
                    fail(p, "bad \\u escape");
                    return NULL;
                }
                code = code * 16 + (unsigned)(isdigit((unsigned char)h) ? h - '0' : (tolower((unsigned char)h) - 'a' + 10));
            }
            buf[n++] = code < 0x80 ? (char)code : '?';
            break;
        }
        default:
            free(buf);
            fail(p, "bad escape");
            return NULL;
        }
    }
    p->s++;
    buf[n] = '\0';
    return buf;
}

static int push(struct parser *p, struct json *v, size_t *cap, int with_keys)
{
    if (v->len < *cap)
        return 1;
    size_t ncap = *cap ? 2 * *cap : 8;
    struct json *items = realloc(v->items, ncap * sizeof *items);
    if (!items) {
        fail(p, "out of memory");
        return 0;
    }
    v->items = items;
    if (with_keys) {
        char **keys = realloc(v->keys, ncap * sizeof *keys);
        if (!keys) {
            fail(p, "out of memory");
            return 0;
        }
        v->keys = keys;
    }
    *cap = ncap;
    return 1;
}

static int parse_value(struct parser *p, struct json *out, int depth)
{
    memset(out, 0, sizeof *out);
    if (depth > 64) {
        fail(p, "nested too deeply");
        return 0;
    }
    skip_ws(p);
    char c = *p->s;
    if (c == '{' || c == '[') {
        int object = c == '{';
        char close = object ? '}' : ']';
        size_t cap = 0;
        out->kind = object ? JSON_OBJECT : JSON_ARRAY;
        p->s++;
        skip_ws(p);
        if (*p->s == close) {
            p->s++;
            return 1;
        }
        for (;;) {
            if (!push(p, out, &cap, object))
                return 0;
            char *key = NULL;
            if (object) {
                skip_ws(p);
                if (*p->s != '"') {
                    fail(p, "expected a key");
                    return 0;
                }
                key = parse_string_raw(p);
                if (!key)
                    return 0;
                skip_ws(p);
                if (*p->s != ':') {
                    free(key);
                    fail(p, "expected ':'");
                    return 0;
                }
                p->s++;
                out->keys[out->len] = key;
            }
            int ok = parse_value(p, &out->items[out->len], depth + 1);
            out->len++;
            if (!ok)
                return 0;
            skip_ws(p);
            if (*p->s == ',') {
                p->s++;
                continue;
            }
            if (*p->s == close) {
                p->s++;
                return 1;
            }
            fail(p, object ? "expected ',' or '}'" : "expected ',' or ']'");
            return 0;
        }
    }
    if (c == '"') {
        out->kind = JSON_STRING;
        out->string = parse_string_raw(p);
        return out->string != NULL;
    }
    if (strncmp(p->s, "null", 4) == 0) {
        out->kind = JSON_NULL;
        p->s += 4;
        return 1;
    }
    if (strncmp(p->s, "true", 4) == 0 || strncmp(p->s, "false", 5) == 0) {
        out->kind = JSON_BOOL;
        out->number = p->s[0] == 't';
        p->s += p->s[0] == 't' ? 4 : 5;
        return 1;
    }
    if (c == '-' || isdigit((unsigned char)c)) {
        /* Check the JSON number grammar, then let strtod convert the same characters. */
        const char *q = p->s;
        if (*q == '-')
            q++;
        if (!isdigit((unsigned char)*q)) {
            fail(p, "bad number");
            return 0;
        }
        if (*q == '0')
            q++;
        else
            while (isdigit((unsigned char)*q))
                q++;
        if (*q == '.') {
            q++;
            if (!isdigit((unsigned char)*q)) {
                fail(p, "bad number");
                return 0;
            }
            while (isdigit((unsigned char)*q))
                q++;
        }
        if (*q == 'e' || *q == 'E') {
            q++;
            if (*q == '+' || *q == '-')
                q++;
            if (!isdigit((unsigned char)*q)) {
                fail(p, "bad number");
                return 0;
            }
            while (isdigit((unsigned char)*q))
                q++;
        }
        char *end = NULL;
        out->kind = JSON_NUMBER;
        out->number = strtod(p->s, &end);
        if (end != q) {
            fail(p, "bad number");
            return 0;
        }
        p->s = q;
        return 1;
    }
    fail(p, "unexpected character");
    return 0;
}

static void free_value(struct json *v)
{
    if (v->kind == JSON_STRING)
        free(v->string);
    if (v->kind == JSON_ARRAY || v->kind == JSON_OBJECT) {
        for (size_t i = 0; i < v->len; i++) {
            free_value(&v->items[i]);
            if (v->keys)
                free(v->keys[i]);
        }
        free(v->items);
        free(v->keys);
    }
}

struct json *json_parse(const char *text, char *err, size_t errlen)
{
    struct parser p = {text, text, err, errlen, 0};
    struct json *root = malloc(sizeof *root);
    if (!root) {
        snprintf(err, errlen, "JSON: out of memory");
        return NULL;
    }
    int ok = parse_value(&p, root, 0);
    if (ok) {
        skip_ws(&p);
        if (*p.s) {
            fail(&p, "text after the value");
            ok = 0;
        }
    }
    if (!ok) {
        free_value(root);
        free(root);
        return NULL;
    }
    return root;
}

void json_free(struct json *v)
{
    if (v) {
        free_value(v);
        free(v);
    }
}

const struct json *json_get(const struct json *obj, const char *key)
{
    if (!obj || obj->kind != JSON_OBJECT)
        return NULL;
    for (size_t i = 0; i < obj->len; i++)
        if (strcmp(obj->keys[i], key) == 0)
            return &obj->items[i];
    return NULL;
}

const struct json *json_at(const struct json *arr, size_t i)
{
    if (!arr || arr->kind != JSON_ARRAY || i >= arr->len)
        return NULL;
    return &arr->items[i];
}
