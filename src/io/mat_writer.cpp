#include <matio.h>

#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "hydrosteer/io/error.hpp"
#include "hydrosteer/io/trace_writers.hpp"

namespace hydrosteer::io {

namespace {
struct MatCloser {
  void operator()(mat_t* mat) const noexcept { Mat_Close(mat); }
};
struct VarFreer {
  void operator()(matvar_t* var) const noexcept { Mat_VarFree(var); }
};
}  // namespace

void write_trace_mat(const std::filesystem::path& file, const sim::TraceRecorder& trace,
                     MatVersion version) {
  const mat_ft format = version == MatVersion::kV73 ? MAT_FT_MAT73 : MAT_FT_MAT5;
  std::unique_ptr<mat_t, MatCloser> mat(Mat_CreateVer(file.c_str(), nullptr, format));
  if (!mat) {
    throw OutputError(fmt::format("cannot create {} (MAT {})", file.string(),
                                  version == MatVersion::kV73 ? "7.3" : "5"));
  }
  const auto& names = trace.column_names();
  std::vector<const char*> field_names;
  field_names.reserve(names.size());
  for (const auto& name : names) field_names.push_back(name.c_str());
  std::size_t struct_dims[2] = {1, 1};
  std::unique_ptr<matvar_t, VarFreer> record(
      Mat_VarCreateStruct("trace", 2, struct_dims, field_names.data(),
                          static_cast<unsigned>(field_names.size())));
  if (!record) throw OutputError("matio could not create the trace struct");
  for (std::size_t c = 0; c < names.size(); ++c) {
    std::size_t dims[2] = {trace.rows(), 1};
    // MAT_F_DONT_COPY_DATA: matio reads the trace's own column (no second copy of a long
    // trace in memory: the run budget counts the trace once) and never writes to or frees it.
    matvar_t* field = Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                                    const_cast<double*>(trace.column(c).data()),
                                    MAT_F_DONT_COPY_DATA);
    if (field == nullptr) throw OutputError("matio could not create column " + names[c]);
    Mat_VarSetStructFieldByIndex(record.get(), c, 0, field);  // the struct owns it now
  }
  if (Mat_VarWrite(mat.get(), record.get(), MAT_COMPRESSION_NONE) != 0) {
    throw OutputError(fmt::format("cannot write {}", file.string()));
  }
  record.reset();
  if (Mat_Close(mat.release()) != 0) {  // the last buffered bytes: a full disk shows here
    throw OutputError(fmt::format("cannot write {}", file.string()));
  }
}

}  // namespace hydrosteer::io
