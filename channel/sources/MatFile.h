#pragma once

#include <cstdint>
#include <string>
#include <vector>

// Why this is not libmatio (issue 14, item 4). Debian's libmatio-dev 1.5.23 reads ds1's two files
// to the same doubles, but it is worse at the one thing this reader must do besides: refuse a bad
// file rather than import other numbers.
// - matio never checks zlib's Adler-32: it inflates a compressed element only until the variable's
//   bytes are out (Inflate/InflateData in its src/inflate.c stop when the output buffer is full)
//   and never reaches the stream's trailer. Of the 395,760 one-byte changes of Num_inters.mat
//   after its header, 161,434 (41%) read with matio as other numbers, with no error and no log
//   message, 135,437 of them still non-negative integers <= 10 that the importer accepts; e.g.
//   byte 1679 0x1a -> 0x32 turns Num_inters(754, 12) from 1 into 2 and Num_inters(760, 12) from
//   2 into 3 (orisPerShot.mat: 68,589 of 396,525). This reader inflates each element to its end
//   and throws ("incorrect data check") on all but 201 of those changes (Adler-32 collisions).
// - A truncated file is only a warning to matio: the variable comes back, its values all zeros.
//   Seeing the warning takes Mat_LogInitFunc, a process-wide hook, which also installs an HDF5
//   automatic error handler (H5Eset_auto2) that empties HDF5's error stack, the stack
//   cosim/records/TrajectoryFile.cpp reads its error messages from.
// - An empty file opens as a level-4 MAT file with no variables.
// Checking the streams before handing the file to matio would keep this file's element walk and
// inflate, and add a dependency (libmatio, which links libhdf5) for the rest.
//
// A minimal reader of MATLAB level-5 .mat files: the 128-byte header, then top-level data
// elements, each a miMATRIX or a zlib-compressed (miCOMPRESSED) miMATRIX. Numeric arrays of
// every class (double, single, int8..uint64) are read, whatever type MATLAB stored them in,
// into doubles in MATLAB's column-major order; cells, structs, chars, sparse and objects are
// skipped. Little-endian files only. Malformed or truncated files throw std::runtime_error
// naming the file and the byte offset.
namespace canyon::channel {

struct MatVariable {
  std::string name;
  int mx_class = 0;                ///< MATLAB mxClassID (6 double, 9 uint8, ...)
  std::vector<std::int64_t> dims;  ///< at least 2
  std::vector<double> real;        ///< column-major, numel() values
  std::vector<double> imag;        ///< empty unless complex

  std::int64_t numel() const;
  std::int64_t rows() const { return dims.empty() ? 0 : dims[0]; }
  std::int64_t cols() const;  ///< product of dims[1..]
  /// Element (i, j) of a 2-D array, 0-based.
  double at(std::int64_t i, std::int64_t j) const { return real[j * rows() + i]; }
};

class MatFile {
 public:
  /// Reads every numeric variable of `path`; throws std::runtime_error on I/O or format errors.
  static MatFile read(const std::string& path);

  const std::string& path() const { return path_; }
  const std::vector<MatVariable>& variables() const { return variables_; }
  /// nullptr when there is no numeric variable of that name.
  const MatVariable* find(const std::string& name) const;
  /// Throws std::runtime_error naming the file and the variable when it is absent.
  const MatVariable& get(const std::string& name) const;

 private:
  std::string path_;
  std::vector<MatVariable> variables_;
};

}  // namespace canyon::channel
