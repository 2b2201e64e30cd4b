// libhydrosteer_matio.so: the only code that calls matio (mat_plugin_abi.h says why it is a
// plug-in). It writes a tree of named values and knows nothing else of hydrosteer; it throws
// nothing across the C boundary (errors come back as text).
#include <matio.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "mat_plugin_abi.h"

namespace {

struct MatCloser {
  void operator()(mat_t* mat) const noexcept { Mat_Close(mat); }
};
struct VarFreer {
  void operator()(matvar_t* var) const noexcept { Mat_VarFree(var); }
};
using Var = std::unique_ptr<matvar_t, VarFreer>;

struct Failure {
  std::string message;
};

Var make_var(const hydrosteer_mat_value& value) {
  switch (value.kind) {
    case HYDROSTEER_MAT_DOUBLE: {
      std::size_t dims[2] = {value.rows, value.cols};
      // MAT_F_DONT_COPY_DATA: matio reads the caller's column (no second copy of a long trace
      // in memory: the run budget counts the trace once) and never writes to or frees it.
      Var var(Mat_VarCreate(value.name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                            const_cast<double*>(value.data), MAT_F_DONT_COPY_DATA));
      if (!var) throw Failure{std::string("matio could not create the double array ") + value.name};
      return var;
    }
    case HYDROSTEER_MAT_TEXT: {
      std::size_t dims[2] = {1, std::strlen(value.text)};
      Var var(Mat_VarCreate(value.name, MAT_C_CHAR, MAT_T_UTF8, 2, dims,
                            const_cast<char*>(value.text), MAT_F_DONT_COPY_DATA));
      if (!var) throw Failure{std::string("matio could not create the text ") + value.name};
      return var;
    }
    case HYDROSTEER_MAT_LOGICAL: {
      std::size_t dims[2] = {1, 1};
      unsigned char flag = value.logical != 0 ? 1 : 0;  // copied (no MAT_F_DONT_COPY_DATA)
      Var var(Mat_VarCreate(value.name, MAT_C_UINT8, MAT_T_UINT8, 2, dims, &flag,
                            MAT_F_LOGICAL));
      if (!var) throw Failure{std::string("matio could not create the logical ") + value.name};
      return var;
    }
    case HYDROSTEER_MAT_STRUCT: {
      std::vector<const char*> names;
      names.reserve(value.field_count);
      for (std::size_t i = 0; i < value.field_count; ++i) names.push_back(value.fields[i].name);
      std::size_t dims[2] = {1, 1};
      Var record(Mat_VarCreateStruct(value.name, 2, dims, names.data(),
                                     static_cast<unsigned>(names.size())));
      if (!record) throw Failure{std::string("matio could not create the struct ") + value.name};
      for (std::size_t i = 0; i < value.field_count; ++i) {
        Var field = make_var(value.fields[i]);
        // The struct owns the field from here on (Mat_VarFree of the struct frees it); it
        // returns the field it replaces, none in a new struct.
        Mat_VarSetStructFieldByIndex(record.get(), i, 0, field.release());
      }
      return record;
    }
    case HYDROSTEER_MAT_TEXT_CELL: {
      std::size_t dims[2] = {value.field_count, 1};
      Var cell(Mat_VarCreate(value.name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0));
      if (!cell) throw Failure{std::string("matio could not create the cell array ") + value.name};
      for (std::size_t i = 0; i < value.field_count; ++i) {
        if (value.fields[i].kind != HYDROSTEER_MAT_TEXT) {
          throw Failure{std::string("the cell array ") + value.name + " holds text only"};
        }
        Var item = make_var(value.fields[i]);
        // The cell owns the item from here on (Mat_VarFree of the cell frees it).
        Mat_VarSetCell(cell.get(), static_cast<int>(i), item.release());
      }
      return cell;
    }
    default:
      throw Failure{"unknown value kind for " + std::string(value.name)};
  }
}

void copy_message(const std::string& message, char* error, std::size_t capacity) {
  if (error == nullptr || capacity == 0) return;
  std::snprintf(error, capacity, "%s", message.c_str());
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) int hydrosteer_mat_plugin_abi(void) {
  return HYDROSTEER_MAT_PLUGIN_ABI;
}

__attribute__((visibility("default"))) int hydrosteer_mat_write(
    const char* path, int mat73, const hydrosteer_mat_value* variables, std::size_t count,
    char* error, std::size_t error_capacity) {
  try {
    std::unique_ptr<mat_t, MatCloser> mat(
        Mat_CreateVer(path, nullptr, mat73 != 0 ? MAT_FT_MAT73 : MAT_FT_MAT5));
    if (!mat) {
      throw Failure{std::string("cannot create ") + path + (mat73 != 0 ? " (MAT 7.3)" : " (MAT 5)")};
    }
    for (std::size_t i = 0; i < count; ++i) {
      const Var var = make_var(variables[i]);
      if (Mat_VarWrite(mat.get(), var.get(), MAT_COMPRESSION_NONE) != 0) {
        throw Failure{std::string("cannot write ") + path};
      }
    }
    if (Mat_Close(mat.release()) != 0) {  // the last buffered bytes: a full disk shows here
      throw Failure{std::string("cannot write ") + path};
    }
    return 0;
  } catch (const Failure& failure) {
    copy_message(failure.message, error, error_capacity);
  } catch (const std::bad_alloc&) {
    copy_message(std::string("out of memory writing ") + path, error, error_capacity);
  } catch (...) {
    copy_message(std::string("unexpected failure writing ") + path, error, error_capacity);
  }
  return 1;
}

}  // extern "C"
