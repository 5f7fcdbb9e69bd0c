#include "channel/sources/MatFile.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <zlib.h>

namespace canyon::channel {
namespace {

// Data types (miXXX) and classes (mxXXX_CLASS) of the level-5 format.
enum : std::uint32_t {
  miINT8 = 1,
  miUINT8 = 2,
  miINT16 = 3,
  miUINT16 = 4,
  miINT32 = 5,
  miUINT32 = 6,
  miSINGLE = 7,
  miDOUBLE = 9,
  miINT64 = 12,
  miUINT64 = 13,
  miMATRIX = 14,
  miCOMPRESSED = 15,
  miUTF8 = 16,
};
constexpr int kFirstNumericClass = 6;  // mxDOUBLE_CLASS
constexpr int kLastNumericClass = 15;  // mxUINT64_CLASS
constexpr std::size_t kHeaderBytes = 128;

/// A byte range being parsed. `base` is the offset of its first byte in the file, or, inside a
/// compressed element, in that element's decompressed data (`compressed_at` is then the file
/// offset of the element), so that messages point at the right byte.
class Reader {
 public:
  static constexpr std::size_t kNotCompressed = static_cast<std::size_t>(-1);

  Reader(const std::string& path, const std::uint8_t* data, std::size_t size, std::size_t base,
         std::size_t compressed_at = kNotCompressed)
      : path_(path), data_(data), size_(size), base_(base), compressed_at_(compressed_at) {}

  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }
  bool atEnd() const { return pos_ >= size_; }

  [[noreturn]] void fail(const std::string& what) const {
    std::ostringstream os;
    os << path_ << ": " << what << " at byte " << (base_ + pos_);
    if (compressed_at_ != kNotCompressed)
      os << " of the decompressed data of the compressed element at byte " << compressed_at_;
    throw std::runtime_error(os.str());
  }

  void need(std::size_t bytes, const char* what) const {
    if (remaining() < bytes) {
      fail(std::string("truncated file: ") + what + " needs " + std::to_string(bytes) + " bytes, " +
           std::to_string(remaining()) + " left");
    }
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v;
    std::memcpy(&v, data_ + pos_, 4);
    pos_ += 4;
    return v;
  }
  const std::uint8_t* take(std::size_t bytes, const char* what) {
    need(bytes, what);
    const std::uint8_t* p = data_ + pos_;
    pos_ += bytes;
    return p;
  }
  void skip(std::size_t bytes, const char* what) { (void)take(bytes, what); }
  /// Skips the padding that aligns normal elements to 8 bytes (may be absent at the very end).
  void pad8(std::size_t element_bytes) {
    const std::size_t padding = (8 - element_bytes % 8) % 8;
    pos_ += std::min(padding, remaining());
  }

  std::size_t base() const { return base_; }

 private:
  const std::string& path_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t base_;
  std::size_t compressed_at_;
  std::size_t pos_ = 0;
};

struct Element {
  std::uint32_t type = 0;
  std::uint32_t bytes = 0;
  const std::uint8_t* data = nullptr;
};

/// Reads one element (tag and data, skipping its padding), small-element format included.
Element readElement(Reader* r, const char* what, bool padded = true) {
  Element e;
  const std::uint32_t first = r->u32(what);
  if ((first >> 16) != 0) {  // small data element: size in the upper half, data in 4 bytes
    e.type = first & 0xFFFFU;
    e.bytes = first >> 16;
    if (e.bytes > 4) r->fail(std::string("bad small element size in ") + what);
    e.data = r->take(4, what);
    return e;
  }
  e.type = first;
  e.bytes = r->u32(what);
  e.data = r->take(e.bytes, what);
  if (padded) r->pad8(e.bytes);
  return e;
}

std::size_t typeSize(std::uint32_t type) {
  switch (type) {
    case miINT8:
    case miUINT8:
    case miUTF8:
      return 1;
    case miINT16:
    case miUINT16:
      return 2;
    case miINT32:
    case miUINT32:
    case miSINGLE:
      return 4;
    case miDOUBLE:
    case miINT64:
    case miUINT64:
      return 8;
    default:
      return 0;
  }
}

template <typename T>
double load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

void readNumeric(const Reader& r, const Element& e, std::int64_t count, const char* part,
                 std::vector<double>* out) {
  const std::size_t size = typeSize(e.type);
  if (size == 0 || e.type == miUTF8)
    r.fail(std::string("unsupported data type ") + std::to_string(e.type) + " for " + part);
  if (static_cast<std::int64_t>(e.bytes / size) != count || e.bytes % size != 0) {
    r.fail(std::string(part) + " holds " + std::to_string(e.bytes / size) +
           " values, dimensions say " + std::to_string(count));
  }
  out->resize(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i) {
    const std::uint8_t* p = e.data + i * size;
    double v = 0.0;
    switch (e.type) {
      case miINT8:
        v = load<std::int8_t>(p);
        break;
      case miUINT8:
        v = load<std::uint8_t>(p);
        break;
      case miINT16:
        v = load<std::int16_t>(p);
        break;
      case miUINT16:
        v = load<std::uint16_t>(p);
        break;
      case miINT32:
        v = load<std::int32_t>(p);
        break;
      case miUINT32:
        v = load<std::uint32_t>(p);
        break;
      case miSINGLE:
        v = load<float>(p);
        break;
      case miDOUBLE:
        v = load<double>(p);
        break;
      case miINT64:
        v = load<std::int64_t>(p);
        break;
      case miUINT64:
        v = load<std::uint64_t>(p);
        break;
      default:
        break;
    }
    (*out)[static_cast<std::size_t>(i)] = v;
  }
}

/// Parses the contents of a miMATRIX element; returns false for non-numeric classes (skipped).
bool parseMatrix(Reader* r, MatVariable* var) {
  const Element flags = readElement(r, "array flags");
  if (flags.type != miUINT32 || flags.bytes != 8) r->fail("bad array flags subelement");
  std::uint32_t flag_word;
  std::memcpy(&flag_word, flags.data, 4);
  var->mx_class = static_cast<int>(flag_word & 0xFFU);
  const bool complex = (flag_word & 0x800U) != 0;
  if (var->mx_class < kFirstNumericClass || var->mx_class > kLastNumericClass) return false;

  const Element dims = readElement(r, "dimensions");
  if (dims.type != miINT32 || dims.bytes < 8 || dims.bytes % 4 != 0)
    r->fail("bad dimensions subelement");
  var->dims.resize(dims.bytes / 4);
  for (std::size_t i = 0; i < var->dims.size(); ++i) {
    std::int32_t d;
    std::memcpy(&d, dims.data + 4 * i, 4);
    if (d < 0) r->fail("negative dimension");
    var->dims[i] = d;
  }
  const Element name = readElement(r, "array name");
  if (name.type != miINT8 && name.type != miUINT8 && name.type != miUTF8)
    r->fail("bad array name subelement");
  var->name.assign(reinterpret_cast<const char*>(name.data), name.bytes);

  const std::int64_t count = var->numel();
  const Element real = readElement(r, "real part");
  readNumeric(*r, real, count, "real part", &var->real);
  if (complex) {
    const Element imag = readElement(r, "imaginary part");
    readNumeric(*r, imag, count, "imaginary part", &var->imag);
  }
  return true;
}

std::vector<std::uint8_t> inflateElement(const Reader& r, const Element& e) {
  std::vector<std::uint8_t> out(std::max<std::size_t>(4 * e.bytes, 1024));
  z_stream zs;
  std::memset(&zs, 0, sizeof(zs));
  if (inflateInit(&zs) != Z_OK) r.fail("zlib initialisation failed");
  zs.next_in = const_cast<Bytef*>(e.data);
  zs.avail_in = e.bytes;
  int status = Z_OK;
  while (status == Z_OK) {
    if (zs.total_out == out.size()) out.resize(2 * out.size());
    zs.next_out = out.data() + zs.total_out;
    zs.avail_out = static_cast<uInt>(out.size() - zs.total_out);
    status = inflate(&zs, Z_NO_FLUSH);
    if (status == Z_BUF_ERROR && zs.avail_in == 0) break;  // input ended before the stream
    if (status == Z_BUF_ERROR) status = Z_OK;              // output full: grow and go on
  }
  const std::size_t produced = zs.total_out;
  inflateEnd(&zs);
  if (status != Z_STREAM_END) {
    r.fail(std::string("corrupt or truncated compressed element (zlib: ") +
           (zs.msg != nullptr ? zs.msg : "stream ended early") + ")");
  }
  out.resize(produced);
  return out;
}

}  // namespace

std::int64_t MatVariable::numel() const {
  if (dims.empty()) return 0;
  std::int64_t n = 1;
  for (std::int64_t d : dims) n *= d;
  return n;
}

std::int64_t MatVariable::cols() const {
  if (dims.size() < 2) return dims.empty() ? 0 : 1;
  std::int64_t n = 1;
  for (std::size_t i = 1; i < dims.size(); ++i) n *= dims[i];
  return n;
}

MatFile MatFile::read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  MatFile file;
  file.path_ = path;
  Reader top(path, bytes.data(), bytes.size(), 0);
  top.need(kHeaderBytes, "the 128-byte header");
  if (std::memcmp(bytes.data(), "MATLAB 5.0 MAT-file", 19) != 0)
    top.fail("not a MATLAB level-5 file (header text)");
  if (bytes[126] != 'I' || bytes[127] != 'M') {
    top.skip(126, "header");
    top.fail("unsupported byte order (only little-endian 'IM' files are read)");
  }
  top.skip(kHeaderBytes, "header");
  while (!top.atEnd()) {
    const std::size_t element_start = top.position();
    const Element e = readElement(&top, "data element", /*padded=*/false);
    if (e.type == miCOMPRESSED) {
      const std::vector<std::uint8_t> inflated = inflateElement(top, e);
      Reader inner(path, inflated.data(), inflated.size(), 0, element_start);
      const Element matrix = readElement(&inner, "compressed matrix");
      if (matrix.type != miMATRIX) continue;
      Reader body(path, matrix.data, matrix.bytes, 8, element_start);
      MatVariable var;
      if (parseMatrix(&body, &var)) file.variables_.push_back(std::move(var));
    } else {
      top.pad8(e.bytes);
      if (e.type != miMATRIX) continue;
      Reader body(path, e.data, e.bytes, element_start + 8);
      MatVariable var;
      if (parseMatrix(&body, &var)) file.variables_.push_back(std::move(var));
    }
  }
  return file;
}

const MatVariable* MatFile::find(const std::string& name) const {
  for (const MatVariable& v : variables_) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

const MatVariable& MatFile::get(const std::string& name) const {
  const MatVariable* v = find(name);
  if (v == nullptr)
    throw std::runtime_error(path_ + ": no numeric variable '" + name + "' in the file");
  return *v;
}

}  // namespace canyon::channel
