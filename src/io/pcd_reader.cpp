#include <predmap/common/error.h>
#include <predmap/io/pcd_reader.h>

#include <pcl/io/lzf.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace predmap {

namespace {

using Field = pcl::PCLPointField;

// Splits text into whitespace-separated tokens (no allocation of the text itself).
std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// Reads one '\n'-terminated line from `text` at `pos` (a trailing '\r' dropped).
std::string_view nextLine(std::string_view text, std::size_t& pos) {
  const std::size_t end = std::min(text.find('\n', pos), text.size());
  std::string_view line = text.substr(pos, end - pos);
  pos = end < text.size() ? end + 1 : end;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// Builds and throws "cannot read 'NAME' as a PCD file: WHAT".
class Complaint {
public:
  explicit Complaint(const std::string& name)
      : prefix_("cannot read '" + name + "' as a PCD file: ") {}
  [[noreturn]] void operator()(const std::string& what) const {
    // A hostile file's bytes end up in the message: keep it one printable, short line.
    std::string text = what.substr(0, 300);
    for (char& ch : text)
      if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) == 0x7f) ch = '?';
    throw Error(prefix_ + text);
  }

private:
  std::string prefix_;
};

std::uint64_t toUnsigned(std::string_view token, const char* field, const Complaint& fail) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size())
    fail(std::string(field) + " '" + std::string(token) + "' is not a non-negative whole number");
  return v;
}

double toReal(std::string_view token, const char* field, const Complaint& fail) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double v = 0.0;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size())
    fail(std::string(field) + " '" + std::string(token) + "' is not a number");
  return v;
}

// PCL's datatype for a TYPE and SIZE, or 0 for a combination PCD does not have.
std::uint8_t datatypeCode(char type, std::uint64_t size) {
  const int i = size == 1 ? 0 : size == 2 ? 1 : size == 4 ? 2 : size == 8 ? 3 : -1;
  if (i < 0) return 0;
  static constexpr std::uint8_t kInt[] = {Field::INT8, Field::INT16, Field::INT32, Field::INT64};
  static constexpr std::uint8_t kUint[] = {Field::UINT8, Field::UINT16, Field::UINT32,
                                           Field::UINT64};
  static constexpr std::uint8_t kFloat[] = {0, 0, Field::FLOAT32, Field::FLOAT64};
  return type == 'I' ? kInt[i] : type == 'U' ? kUint[i] : type == 'F' ? kFloat[i] : 0;
}

std::uint8_t datatypeOf(std::string_view type, std::uint64_t size, const std::string& name,
                        const Complaint& fail) {
  const std::uint8_t code = type.size() == 1 ? datatypeCode(type[0], size) : 0;
  if (code == 0)
    fail("field '" + name.substr(0, 40) + "' has TYPE " + std::string(type.substr(0, 8)) +
         " with SIZE " + std::to_string(size) +
         " (TYPE must be I, U or F; SIZE 1, 2, 4 or 8; F only 4 or 8)");
  return code;
}

// The header's lines by keyword, each at most once; DATA ends the header.
struct HeaderLines {
  std::vector<std::string_view> fields, sizes, types, counts, viewpoint;
  std::string_view width, height, points, data;
  bool has_counts = false, has_viewpoint = false;
};

HeaderLines readHeaderLines(std::string_view file, std::size_t& pos, const Complaint& fail) {
  HeaderLines h;
  std::vector<std::string> seen;
  constexpr std::size_t kMaxHeaderBytes = 1 << 16;
  for (int line_no = 1; pos < file.size(); ++line_no) {
    const std::string_view line = nextLine(file, pos);
    if (pos > kMaxHeaderBytes) fail("no DATA line in the first 64 KiB (not a PCD file?)");
    const auto t = tokens(line);
    if (t.empty() || t[0].front() == '#') continue;
    const std::string key(t[0]);
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      fail("header line " + std::to_string(line_no) + ": " + key + " appears twice");
    seen.push_back(key);
    const std::vector<std::string_view> args(t.begin() + 1, t.end());
    const auto single = [&]() {
      if (args.size() != 1)
        fail(key + " needs exactly one value (header line " + std::to_string(line_no) + ")");
      return args[0];
    };
    if (key == "VERSION") continue;
    if (key == "FIELDS" || key == "COLUMNS")
      h.fields = args;
    else if (key == "SIZE")
      h.sizes = args;
    else if (key == "TYPE")
      h.types = args;
    else if (key == "COUNT")
      h.counts = args, h.has_counts = true;
    else if (key == "VIEWPOINT")
      h.viewpoint = args, h.has_viewpoint = true;
    else if (key == "WIDTH")
      h.width = single();
    else if (key == "HEIGHT")
      h.height = single();
    else if (key == "POINTS")
      h.points = single();
    else if (key == "DATA") {
      h.data = single();
      return h;
    } else {
      fail("header line " + std::to_string(line_no) + ": unknown keyword '" + key.substr(0, 40) +
           "'");
    }
  }
  fail("the header has no DATA line (not a PCD file, or cut short)");
}

// One field's place in a point, in FIELDS order, '_' padding included: what the body
// decoders need beyond the PCL layout (which leaves padding out).
struct Column {
  std::size_t offset, size, count;
  std::uint8_t datatype;
  bool padding;
  std::size_t bytes() const { return size * count; }
};

// Fields, offsets and point_step from FIELDS / SIZE / TYPE / COUNT, and the columns; '_'
// (padding) fields keep their bytes but are not listed in the layout.
void buildLayout(const HeaderLines& h, const PcdLimits& limits, pcl::PCLPointCloud2& layout,
                 std::vector<Column>& cols, const Complaint& fail) {
  const std::size_t n = h.fields.size();
  if (n == 0) fail("FIELDS is missing or empty");
  if (n > limits.max_fields)
    fail("FIELDS lists " + std::to_string(n) + " fields (at most " +
         std::to_string(limits.max_fields) + ")");
  if (h.sizes.size() != n)
    fail("SIZE has " + std::to_string(h.sizes.size()) + " values for " + std::to_string(n) +
         " FIELDS");
  if (h.types.size() != n)
    fail("TYPE has " + std::to_string(h.types.size()) + " values for " + std::to_string(n) +
         " FIELDS");
  if (h.has_counts && h.counts.size() != n)
    fail("COUNT has " + std::to_string(h.counts.size()) + " values for " + std::to_string(n) +
         " FIELDS");
  std::size_t offset = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string name(h.fields[i]);
    const std::uint64_t size = toUnsigned(h.sizes[i], "SIZE", fail);
    const std::uint64_t count = h.has_counts ? toUnsigned(h.counts[i], "COUNT", fail) : 1;
    if (count == 0 || count > limits.max_count)
      fail("COUNT " + std::to_string(count) + " of field '" + name + "' is outside 1.." +
           std::to_string(limits.max_count));
    const std::uint8_t datatype = datatypeOf(h.types[i], size, name, fail);
    cols.push_back({offset, size, count, datatype, name == "_"});
    if (name != "_") {
      const bool duplicate = std::any_of(layout.fields.begin(), layout.fields.end(),
                                         [&](const Field& f) { return f.name == name; });
      if (duplicate) fail("field '" + name + "' appears twice in FIELDS");
      Field f;
      f.name = name;
      f.offset = static_cast<pcl::uindex_t>(offset);
      f.datatype = datatype;
      f.count = static_cast<pcl::uindex_t>(count);
      layout.fields.push_back(f);
    }
    offset += size * count;  // bounded: 256 fields x 4096 x 8 bytes
  }
  layout.point_step = static_cast<pcl::uindex_t>(offset);
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find_if(layout.fields.begin(), layout.fields.end(),
                                 [&](const Field& f) { return f.name == axis; });
    if (it == layout.fields.end())
      fail(std::string("it has no '") + axis + "' field (x, y and z are needed)");
    if (it->datatype != Field::FLOAT32 || it->count != 1)
      fail(std::string("field '") + axis + "' must be TYPE F, SIZE 4, COUNT 1");
  }
}

void readDimensions(const HeaderLines& h, const PcdLimits& limits, pcl::PCLPointCloud2& layout,
                    const Complaint& fail) {
  const bool has_w = !h.width.empty(), has_h = !h.height.empty(), has_p = !h.points.empty();
  const std::uint64_t points = has_p ? toUnsigned(h.points, "POINTS", fail) : 0;
  const std::uint64_t width = has_w ? toUnsigned(h.width, "WIDTH", fail) : points;
  const std::uint64_t height = has_h ? toUnsigned(h.height, "HEIGHT", fail) : 1;
  if (!has_w && !has_p) fail("neither WIDTH nor POINTS is given");
  if (width == 0 || height == 0)
    fail("the header declares no points (WIDTH " + std::to_string(width) + ", HEIGHT " +
         std::to_string(height) + ")");
  const std::uint64_t max_points =
      limits.max_cloud_bytes / std::max<std::size_t>(layout.point_step, 1);
  if (width > max_points || height > max_points || width * height > max_points)
    fail("WIDTH x HEIGHT = " + std::to_string(width) + " x " + std::to_string(height) +
         " points of " + std::to_string(layout.point_step) + " bytes exceed the " +
         std::to_string(limits.max_cloud_bytes >> 20) + " MiB limit");
  if (has_p && points != width * height)
    fail("POINTS " + std::to_string(points) +
         " is not WIDTH x HEIGHT = " + std::to_string(width * height));
  layout.width = static_cast<pcl::uindex_t>(width);
  layout.height = static_cast<pcl::uindex_t>(height);
  layout.row_step = static_cast<pcl::uindex_t>(width * layout.point_step);
}

void readViewpoint(const HeaderLines& h, PcdHeader& out, const Complaint& fail) {
  if (!h.has_viewpoint) return;
  if (h.viewpoint.size() != 7) fail("VIEWPOINT needs 7 values (tx ty tz qw qx qy qz)");
  double v[7];
  for (int i = 0; i < 7; ++i) {
    v[i] = toReal(h.viewpoint[i], "VIEWPOINT", fail);
    if (!std::isfinite(v[i]))
      fail("VIEWPOINT value '" + std::string(h.viewpoint[i]) + "' is not finite");
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (q.norm() < 1e-6) fail("VIEWPOINT has a zero quaternion (qw qx qy qz = 0 0 0 0)");
  out.origin = Eigen::Vector4f(static_cast<float>(v[0]), static_cast<float>(v[1]),
                               static_cast<float>(v[2]), 0.f);
  out.orientation = q.normalized().cast<float>();
}

// ---- bodies ----

// Stores one ASCII value as the field's binary type; false if it does not parse or fit.
bool storeAscii(std::string_view token, std::uint8_t datatype, std::uint8_t* dst) {
  const char* b = token.data();
  const char* e = b + token.size();
  const auto integral = [&](auto tag) {
    using T = decltype(tag);
    T v{};
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e) return false;
    std::memcpy(dst, &v, sizeof v);
    return true;
  };
  switch (datatype) {
    case Field::INT8: return integral(std::int8_t{});
    case Field::UINT8: return integral(std::uint8_t{});
    case Field::INT16: return integral(std::int16_t{});
    case Field::UINT16: return integral(std::uint16_t{});
    case Field::INT32: return integral(std::int32_t{});
    case Field::UINT32: return integral(std::uint32_t{});
    case Field::INT64: return integral(std::int64_t{});
    case Field::UINT64: return integral(std::uint64_t{});
    default: break;
  }
  if (b != e && *b == '+') ++b;
  double v = 0.0;
  const auto r = std::from_chars(b, e, v);
  if (r.ec == std::errc::result_out_of_range)
    v = std::copysign(std::numeric_limits<double>::infinity(), v);
  else if (r.ec != std::errc() || r.ptr != e)
    return false;
  if (datatype == Field::FLOAT32) {
    const float f = static_cast<float>(v);
    std::memcpy(dst, &f, sizeof f);
  } else {
    std::memcpy(dst, &v, sizeof v);
  }
  return true;
}

void readAscii(std::string_view body, const std::vector<Column>& cols, pcl::PCLPointCloud2& blob,
               const Complaint& fail) {
  const std::size_t points = static_cast<std::size_t>(blob.width) * blob.height;
  std::vector<std::uint8_t> types;  // per token: datatype, or 0 for padding (left zero)
  std::vector<std::size_t> offsets;
  for (const Column& c : cols)
    for (std::size_t k = 0; k < c.count; ++k)
      types.push_back(c.padding ? 0 : c.datatype), offsets.push_back(c.offset + k * c.size);
  const std::size_t elements = types.size();  // tokens per line
  // Each value takes at least one byte: a short file cannot make us allocate for points it
  // does not hold.
  if (points > (body.size() + 1) / elements)
    fail("DATA ascii holds at most " + std::to_string(body.size()) + " bytes, too few for " +
         std::to_string(points) + " points (file truncated?)");
  blob.data.assign(points * blob.point_step, 0);
  std::size_t pos = 0, point = 0;
  for (int line_no = 1; pos < body.size(); ++line_no) {
    const auto t = tokens(nextLine(body, pos));
    if (t.empty()) continue;
    if (point == points)
      fail("DATA ascii has more than POINTS = " + std::to_string(points) + " lines");
    if (t.size() != elements)
      fail("data line " + std::to_string(line_no) + " has " + std::to_string(t.size()) +
           " values, expected " + std::to_string(elements));
    std::uint8_t* row = blob.data.data() + point * blob.point_step;
    for (std::size_t k = 0; k < elements; ++k)
      if (types[k] != 0 && !storeAscii(t[k], types[k], row + offsets[k]))
        fail("data line " + std::to_string(line_no) + ": '" + std::string(t[k].substr(0, 40)) +
             "' is not a valid value of its field");
    ++point;
  }
  if (point != points)
    fail("DATA ascii has " + std::to_string(point) + " points, the header declares " +
         std::to_string(points));
}

void readBinary(std::string_view body, pcl::PCLPointCloud2& blob, const Complaint& fail) {
  const std::size_t bytes = static_cast<std::size_t>(blob.width) * blob.height * blob.point_step;
  if (body.size() != bytes)
    fail("DATA binary holds " + std::to_string(body.size()) +
         " bytes, WIDTH x HEIGHT x point size needs " + std::to_string(bytes) +
         (body.size() < bytes ? " (file truncated?)" : ""));
  blob.data.assign(body.begin(), body.end());
}

// PCL's binary_compressed: uint32 compressed size, uint32 uncompressed size, then LZF of
// the data stored field by field (all points' x, then all y, ...), padding left out.
void readCompressed(std::string_view body, const std::vector<Column>& cols,
                    pcl::PCLPointCloud2& blob, const Complaint& fail) {
  const std::size_t points = static_cast<std::size_t>(blob.width) * blob.height;
  std::size_t packed_step = 0;
  for (const Column& c : cols) packed_step += c.padding ? 0 : c.bytes();
  if (body.size() < 8) fail("DATA binary_compressed has no size fields (file truncated?)");
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, body.data(), 4);
  std::memcpy(&uncompressed, body.data() + 4, 4);
  const std::size_t expected = points * packed_step;
  if (uncompressed != expected)
    fail("binary_compressed declares " + std::to_string(uncompressed) +
         " uncompressed bytes, WIDTH x HEIGHT x fields need " + std::to_string(expected));
  if (compressed == 0 || compressed > body.size() - 8)
    fail("binary_compressed declares " + std::to_string(compressed) +
         " compressed bytes, the file holds " + std::to_string(body.size() - 8) +
         (compressed == 0 ? "" : " (file truncated?)"));
  // An LZF token of at most 3 bytes yields at most 264 bytes: more than that cannot be in it.
  if (expected / 88 > compressed + 3)
    fail("binary_compressed: " + std::to_string(compressed) + " compressed bytes cannot hold " +
         std::to_string(expected));
  // Reused between calls: a fresh megabyte per frame costs more in page faults than the
  // decompression itself.
  thread_local std::vector<std::uint8_t> packed;
  if (packed.size() < expected) packed.resize(expected);
  if (packed.capacity() > 4 * expected + (std::size_t{1} << 24))
    std::vector<std::uint8_t>(expected).swap(packed);
  const unsigned got = pcl::lzfDecompress(body.data() + 8, compressed, packed.data(),
                                          static_cast<unsigned>(expected));
  if (got != expected) fail("binary_compressed data is corrupt (LZF decompression failed)");
  blob.data.assign(points * blob.point_step, 0);
  const std::uint8_t* src = packed.data();
  for (const Column& c : cols) {
    if (c.padding) continue;
    for (std::size_t i = 0; i < points; ++i, src += c.bytes())
      std::memcpy(blob.data.data() + i * blob.point_step + c.offset, src, c.bytes());
  }
}

bool allXyzFinite(const pcl::PCLPointCloud2& blob) {
  std::size_t off[3];
  for (int a = 0; a < 3; ++a)
    off[a] = std::find_if(blob.fields.begin(), blob.fields.end(), [&](const Field& f) {
               return f.name == std::string(1, static_cast<char>('x' + a));
             })->offset;
  for (std::size_t p = 0; p + blob.point_step <= blob.data.size(); p += blob.point_step)
    for (int a = 0; a < 3; ++a) {
      float v;
      std::memcpy(&v, blob.data.data() + p + off[a], sizeof v);
      if (!std::isfinite(v)) return false;
    }
  return true;
}

}  // namespace

namespace {

// The validated header and the columns, from one pass over the header lines.
PcdHeader parseHeader(std::string_view file, const PcdLimits& limits, std::vector<Column>& cols,
                      const Complaint& fail) {
  if (file.empty()) fail("the file is empty");
  PcdHeader out;
  std::size_t pos = 0;
  const HeaderLines h = readHeaderLines(file, pos, fail);
  buildLayout(h, limits, out.layout, cols, fail);
  readDimensions(h, limits, out.layout, fail);
  readViewpoint(h, out, fail);
  if (h.data == "ascii")
    out.data = PcdHeader::Data::Ascii;
  else if (h.data == "binary")
    out.data = PcdHeader::Data::Binary;
  else if (h.data == "binary_compressed")
    out.data = PcdHeader::Data::BinaryCompressed;
  else
    fail("DATA '" + std::string(h.data.substr(0, 40)) +
         "' is not ascii, binary or binary_compressed");
  out.body_offset = pos;
  return out;
}

}  // namespace

PcdHeader parsePcdHeader(std::string_view file, const std::string& name, const PcdLimits& limits) {
  std::vector<Column> cols;
  return parseHeader(file, limits, cols, Complaint(name));
}

void parsePcd(std::string_view file, const std::string& name, pcl::PCLPointCloud2& blob,
              Eigen::Vector4f& origin, Eigen::Quaternionf& orientation, const PcdLimits& limits) {
  const Complaint fail(name);
  std::vector<Column> cols;
  PcdHeader header = parseHeader(file, limits, cols, fail);
  const std::string_view body = file.substr(header.body_offset);
  pcl::PCLPointCloud2 out = std::move(header.layout);
  switch (header.data) {
    case PcdHeader::Data::Ascii: readAscii(body, cols, out, fail); break;
    case PcdHeader::Data::Binary: readBinary(body, out, fail); break;
    case PcdHeader::Data::BinaryCompressed: readCompressed(body, cols, out, fail); break;
  }
  out.is_dense = allXyzFinite(out);
  blob = std::move(out);
  origin = header.origin;
  orientation = header.orientation;
}

}  // namespace predmap
