/* Private to the io layer: the C interface between io's .mat writer (mat_file.cpp, linked into
 * every program) and the matio plug-in libhydrosteer_matio.so (matio_plugin.cpp), which io loads
 * with dlopen the first time a .mat is written. libmatio brings HDF5 and, through it, libcurl,
 * OpenSSL, Kerberos, LDAP and ~30 more shared libraries: a program that writes no .mat never
 * loads them (docs/architecture.md, "The matio plug-in").
 *
 * Plain C so that the boundary does not depend on C++ types: the plug-in knows nothing of
 * hydrosteer, it writes a tree of named values. Bump HYDROSTEER_MAT_PLUGIN_ABI whenever a struct
 * or a signature here changes; io refuses a plug-in with another number. */
#ifndef HYDROSTEER_IO_MAT_PLUGIN_ABI_H
#define HYDROSTEER_IO_MAT_PLUGIN_ABI_H

#include <stddef.h>

#define HYDROSTEER_MAT_PLUGIN_ABI 2
#define HYDROSTEER_MAT_PLUGIN_ABI_SYMBOL "hydrosteer_mat_plugin_abi"
#define HYDROSTEER_MAT_PLUGIN_WRITE_SYMBOL "hydrosteer_mat_write"

#ifdef __cplusplus
extern "C" {
#endif

enum hydrosteer_mat_kind {
  HYDROSTEER_MAT_DOUBLE = 0, /* rows x cols doubles, column-major; the data is not copied */
  HYDROSTEER_MAT_TEXT = 1,   /* a 1 x n char row (MATLAB char array), NUL-terminated text */
  HYDROSTEER_MAT_STRUCT = 2, /* a 1 x 1 struct whose fields are `fields` */
  HYDROSTEER_MAT_LOGICAL = 3, /* a 1 x 1 logical: `logical` (0 or 1) */
  HYDROSTEER_MAT_TEXT_CELL = 4 /* a field_count x 1 cell array of char rows: `fields`, each a
                                  HYDROSTEER_MAT_TEXT (their names are ignored) */
};

typedef struct hydrosteer_mat_value {
  const char* name; /* variable or field name (a MATLAB identifier) */
  int kind;         /* enum hydrosteer_mat_kind */
  const double* data;
  size_t rows;
  size_t cols;
  const char* text;
  const struct hydrosteer_mat_value* fields;
  size_t field_count;
  int logical;
} hydrosteer_mat_value;

/* The plug-in's ABI number (HYDROSTEER_MAT_PLUGIN_ABI when it was built). */
typedef int (*hydrosteer_mat_plugin_abi_fn)(void);

/* Creates `path` (MAT 7.3 when mat73 != 0, else MAT 5), writes the `count` variables and closes
 * it. Returns 0 on success; otherwise writes a NUL-terminated message (truncated to
 * error_capacity bytes) into `error` and returns nonzero (the file may be partial: io writes
 * through a temporary and removes it). */
typedef int (*hydrosteer_mat_write_fn)(const char* path, int mat73,
                                       const hydrosteer_mat_value* variables, size_t count,
                                       char* error, size_t error_capacity);

#ifdef __cplusplus
}
#endif

#endif /* HYDROSTEER_IO_MAT_PLUGIN_ABI_H */
