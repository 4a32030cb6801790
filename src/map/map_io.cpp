#include "mavnav/map/map_io.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string_view>

#include "mavnav/core/error.hpp"
#include "mavnav/map/distance_field.hpp"

namespace mavnav::map {
namespace {

constexpr std::string_view kBinaryMagic = "# Octomap OcTree binary file";
constexpr std::string_view kFullMagic = "# Octomap OcTree file";
constexpr int kTreeDepth = 16;
constexpr int kKeyOffset = 32768;  // octomap's tree_max_val: key k is the cube [(k − 32768)·res, …)
// Files above this size are refused before reading: no map we plan on comes close.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{2} << 30;

// liboctomap reports progress and problems on std::cerr; the library never prints, so its output
// is captured for the duration of a call (and dropped: every problem it could report is checked
// by our own validation first).
class SilenceOctomap {
 public:
  SilenceOctomap() : previous_(std::cerr.rdbuf(sink_.rdbuf())) {}
  ~SilenceOctomap() { std::cerr.rdbuf(previous_); }
  SilenceOctomap(const SilenceOctomap&) = delete;
  SilenceOctomap& operator=(const SilenceOctomap&) = delete;

 private:
  std::ostringstream sink_;
  std::streambuf* previous_;
};

[[noreturn]] void bad(const std::string& name, const std::string& problem) {
  throw Error(ErrorKind::kBadInput, name + ": " + problem);
}

std::string read_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(ErrorKind::kIo, name + ": no such file");
  if (std::filesystem::is_directory(path, ec)) bad(name, "is a directory, not a map file");
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) throw Error(ErrorKind::kIo, name + ": cannot read file size (" + ec.message() + ")");
  if (bytes > kMaxFileBytes) bad(name, "file is larger than 2 GiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, name + ": cannot open file");
  std::string text(static_cast<std::size_t>(bytes), '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  if (static_cast<std::uintmax_t>(in.gcount()) != bytes) {
    throw Error(ErrorKind::kIo, name + ": read failed");
  }
  return text;
}

MapFormat format_of(const std::string& text, const std::string& name) {
  if (text.empty()) bad(name, "file is empty");
  if (text.starts_with(kBinaryMagic)) return MapFormat::kOctomapBinary;
  if (text.starts_with(kFullMagic)) return MapFormat::kOctomapFull;
  std::size_t i = 0;
  while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
  if (text.compare(i, 5, "voxel") == 0) return MapFormat::kMovingAi3d;
  bad(name,
      "unrecognised map format (expected an OctoMap .bt/.ot header or a Moving AI 'voxel X Y Z' "
      "header)");
}

// ---------------------------------------------------------------------------------------------
// OctoMap

struct OctomapHeader {
  std::string id;
  std::int64_t size = -1;
  double resolution = 0.0;
  std::size_t data_offset = 0;
};

OctomapHeader parse_octomap_header(const std::string& text, const std::string& name) {
  OctomapHeader header;
  std::size_t pos = text.find('\n');
  if (pos == std::string::npos) bad(name, "truncated OctoMap header");
  ++pos;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) bad(name, "truncated OctoMap header (no 'data' line)");
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string token;
    fields >> token;
    if (token == "data") {
      header.data_offset = pos;
      break;
    }
    if (token == "id") {
      fields >> header.id;
    } else if (token == "size") {
      if (!(fields >> header.size) || header.size < 0 || !(fields >> std::ws).eof()) {
        bad(name, "bad 'size' in OctoMap header: '" + line + "'");
      }
    } else if (token == "res") {
      // A resolution beyond [1e-4, 1e4] m puts the map's corner (key × res) out of range.
      if (!(fields >> header.resolution) || !(fields >> std::ws).eof() ||
          !std::isfinite(header.resolution) || header.resolution < 1e-4 ||
          header.resolution > 1e4) {
        bad(name, "bad 'res' in OctoMap header: '" + line +
                      "' (expected one number from 0.0001 to 10000 m)");
      }
    } else {
      bad(name, "unknown OctoMap header field '" + token + "'");
    }
  }
  if (header.data_offset == 0) bad(name, "truncated OctoMap header (no 'data' line)");
  if (header.id != "OcTree") {
    bad(name, "unsupported OctoMap tree type '" + header.id + "' (only OcTree is supported)");
  }
  if (header.resolution <= 0.0) bad(name, "OctoMap header has no 'res'");
  if (header.size < 0) bad(name, "OctoMap header has no 'size'");
  return header;
}

// Walks the serialised tree without building it, so that a truncated or corrupted stream is
// refused before liboctomap (which does not check) reads it. Returns the number of nodes.
class TreeStreamValidator {
 public:
  TreeStreamValidator(std::string_view data, bool binary, std::string name)
      : data_(data), binary_(binary), name_(std::move(name)) {}

  std::int64_t run() {
    if (binary_) {
      binary_node(0);
    } else {
      full_node(0);
    }
    return nodes_;
  }
  // Nodes with children (each holds liboctomap's array of 8 child pointers).
  [[nodiscard]] std::int64_t inner_nodes() const { return inner_; }

 private:
  unsigned char next_byte() {
    if (pos_ >= data_.size()) bad(name_, "truncated OctoMap data (tree ends early)");
    return static_cast<unsigned char>(data_[pos_++]);
  }
  void binary_node(int depth) {
    ++nodes_;
    const unsigned char lo = next_byte();
    const unsigned char hi = next_byte();
    const unsigned bits = lo | (unsigned{hi} << 8);
    if (bits != 0) ++inner_;
    for (int child = 0; child < 8; ++child) {
      const unsigned pair = (bits >> (2 * child)) & 3U;
      if (pair == 0) continue;
      if (depth + 1 > kTreeDepth) bad(name_, "corrupt OctoMap data (tree deeper than 16 levels)");
      if (pair == 3) {
        binary_node(depth + 1);
      } else {
        ++nodes_;
      }
    }
  }
  void full_node(int depth) {
    ++nodes_;
    float value = 0.0F;
    for (std::size_t i = 0; i < sizeof(float); ++i) {
      reinterpret_cast<unsigned char*>(&value)[i] = next_byte();
    }
    if (!std::isfinite(value)) bad(name_, "corrupt OctoMap data (non-finite occupancy value)");
    const unsigned char children = next_byte();
    if (children != 0) ++inner_;
    for (int child = 0; child < 8; ++child) {
      if ((children >> child) & 1U) {
        if (depth + 1 > kTreeDepth) bad(name_, "corrupt OctoMap data (tree deeper than 16 levels)");
        full_node(depth + 1);
      }
    }
  }

  std::string_view data_;
  bool binary_;
  std::string name_;
  std::size_t pos_ = 0;
  std::int64_t nodes_ = 0;
  std::int64_t inner_ = 0;
};

// What liboctomap allocates to build a tree of `nodes` nodes, `inner` of them with children: a
// node each, an array of 8 child pointers per inner node, and the allocator's bookkeeping per
// allocation. Checked before the tree is built: a few megabytes of stream can describe gigabytes
// of tree (every 2-byte inner node of a .bt may carry 8 leaves).
void check_tree_memory(std::int64_t nodes, std::int64_t inner, std::int64_t limit_bytes,
                       const std::string& name) {
  constexpr double kAllocationOverhead = 16.0;
  const double bytes =
      double(nodes) * (double(sizeof(octomap::OcTreeNode)) + kAllocationOverhead) +
      double(inner) * (8.0 * double(sizeof(octomap::OcTreeNode*)) + kAllocationOverhead);
  if (bytes > double(limit_bytes)) {
    std::ostringstream message;
    message.precision(4);
    message << name << ": OctoMap tree of " << nodes << " nodes needs " << bytes / double(1 << 20)
            << " MiB to read, above the memory limit of " << double(limit_bytes) / double(1 << 20)
            << " MiB (raise the limit)";
    throw Error(ErrorKind::kResourceLimit, message.str());
  }
}

VoxelGrid expand_octree(const octomap::OcTree& tree, const LoadOptions& options,
                        const std::string& name) {
  const double res = tree.getResolution();
  if (tree.size() == 0) bad(name, "OctoMap tree is empty (no known voxels)");
  std::int64_t lo[3] = {std::numeric_limits<std::int64_t>::max(),
                        std::numeric_limits<std::int64_t>::max(),
                        std::numeric_limits<std::int64_t>::max()};
  std::int64_t hi[3] = {std::numeric_limits<std::int64_t>::min(),
                        std::numeric_limits<std::int64_t>::min(),
                        std::numeric_limits<std::int64_t>::min()};
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey key = it.getIndexKey();
    const std::int64_t span = std::int64_t{1} << (kTreeDepth - static_cast<int>(it.getDepth()));
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min<std::int64_t>(lo[a], key[a]);
      hi[a] = std::max<std::int64_t>(hi[a], key[a] + span - 1);
    }
  }
  if (options.crop) {
    const Eigen::AlignedBox3d& box = *options.crop;
    if (!box.min().allFinite() || !box.max().allFinite() || box.isEmpty()) {
      throw Error(ErrorKind::kBadInput, "crop box must be finite with min <= max on every axis");
    }
    for (int a = 0; a < 3; ++a) {
      const auto key_of = [&](double x) {
        return static_cast<std::int64_t>(std::floor(std::clamp(x / res, -1e9, 1e9))) + kKeyOffset;
      };
      lo[a] = std::max(lo[a], key_of(box.min()[a]));
      hi[a] = std::min(hi[a], key_of(box.max()[a]));
    }
    if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]) {
      bad(name, "crop box does not intersect the map");
    }
  }
  const Index3 size(static_cast<int>(hi[0] - lo[0] + 1), static_cast<int>(hi[1] - lo[1] + 1),
                    static_cast<int>(hi[2] - lo[2] + 1));
  check_memory_limit(size, res, options.memory_limit_bytes, name);
  const Eigen::Vector3d origin(static_cast<double>(lo[0] - kKeyOffset) * res,
                               static_cast<double>(lo[1] - kKeyOffset) * res,
                               static_cast<double>(lo[2] - kKeyOffset) * res);
  VoxelGrid grid(size, res, origin, VoxelState::kUnknown);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey key = it.getIndexKey();
    const std::int64_t span = std::int64_t{1} << (kTreeDepth - static_cast<int>(it.getDepth()));
    std::int64_t b0[3];
    std::int64_t b1[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      b0[a] = std::max<std::int64_t>(key[a], lo[a]) - lo[a];
      b1[a] = std::min<std::int64_t>(key[a] + span - 1, hi[a]) - lo[a];
      inside = inside && b0[a] <= b1[a];
    }
    if (!inside) continue;
    const VoxelState state = tree.isNodeOccupied(*it) ? VoxelState::kOccupied : VoxelState::kFree;
    for (std::int64_t z = b0[2]; z <= b1[2]; ++z) {
      for (std::int64_t y = b0[1]; y <= b1[1]; ++y) {
        const std::int64_t row =
            grid.linear_index(Index3(0, static_cast<int>(y), static_cast<int>(z)));
        std::fill(grid.states().begin() + row + b0[0], grid.states().begin() + row + b1[0] + 1,
                  state);
      }
    }
  }
  return grid;
}

VoxelGrid load_octomap(const std::string& text, bool binary, const LoadOptions& options,
                       const std::string& name) {
  const OctomapHeader header = parse_octomap_header(text, name);
  const std::string_view data = std::string_view(text).substr(header.data_offset);
  TreeStreamValidator validator(data, binary, name);
  const std::int64_t nodes = validator.run();
  if (nodes != header.size) {
    bad(name, "OctoMap data holds " + std::to_string(nodes) + " nodes but the header says " +
                  std::to_string(header.size));
  }
  check_tree_memory(nodes, validator.inner_nodes(), options.memory_limit_bytes, name);
  octomap::OcTree tree(header.resolution);
  std::istringstream stream(std::string(data), std::ios::binary);
  const SilenceOctomap quiet;
  if (binary) {
    tree.readBinaryData(stream);
  } else {
    tree.readData(stream);
  }
  if (!stream) bad(name, "OctoMap data could not be read");
  return expand_octree(tree, options, name);
}

// ---------------------------------------------------------------------------------------------
// Moving AI .3dmap

class LineReader {
 public:
  LineReader(const std::string& text, std::string name) : text_(text), name_(std::move(name)) {}
  // Next non-empty line; false at the end.
  bool next(std::string_view& line) {
    while (pos_ < text_.size()) {
      std::size_t end = text_.find('\n', pos_);
      if (end == std::string::npos) end = text_.size();
      line = std::string_view(text_).substr(pos_, end - pos_);
      pos_ = end + 1;
      ++line_number_;
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) {
        line.remove_suffix(1);
      }
      if (!line.empty()) return true;
    }
    return false;
  }
  [[nodiscard]] std::string where() const { return name_ + ":" + std::to_string(line_number_); }

 private:
  const std::string& text_;
  std::string name_;
  std::size_t pos_ = 0;
  std::int64_t line_number_ = 0;
};

// Parses exactly `count` whitespace-separated integers from `line`; false on anything else.
bool parse_ints(std::string_view line, std::int64_t* out, int count) {
  const char* p = line.data();
  const char* end = line.data() + line.size();
  for (int i = 0; i < count; ++i) {
    while (p < end && (*p == ' ' || *p == '\t')) ++p;
    if (p == end) return false;
    const auto [next, ec] = std::from_chars(p, end, out[i]);
    if (ec != std::errc() || (next < end && *next != ' ' && *next != '\t')) return false;
    p = next;
  }
  while (p < end && (*p == ' ' || *p == '\t')) ++p;
  return p == end;
}

// One node of the binary stream: two bytes holding a 2-bit code per child (00 absent, 01 free
// leaf, 10 occupied leaf, 11 inner node), then the inner children in order.
void write_binary_node(const octomap::OcTree& tree, const octomap::OcTreeNode* node,
                       std::ostream& out) {
  unsigned bits = 0;
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    const octomap::OcTreeNode* child = tree.getNodeChild(node, i);
    const unsigned code = tree.nodeHasChildren(child) ? 3U : (tree.isNodeOccupied(child) ? 2U : 1U);
    bits |= code << (2 * i);
  }
  out.put(static_cast<char>(bits & 0xFFU));
  out.put(static_cast<char>((bits >> 8) & 0xFFU));
  for (unsigned i = 0; i < 8; ++i) {
    if (!tree.nodeChildExists(node, i)) continue;
    const octomap::OcTreeNode* child = tree.getNodeChild(node, i);
    if (tree.nodeHasChildren(child)) write_binary_node(tree, child, out);
  }
}

}  // namespace

const char* to_string(MapFormat f) {
  switch (f) {
    case MapFormat::kOctomapBinary:
      return "octomap-bt";
    case MapFormat::kOctomapFull:
      return "octomap-ot";
    case MapFormat::kMovingAi3d:
      return "movingai-3dmap";
  }
  return "?";
}

void check_memory_limit(const Index3& size, double resolution, std::int64_t limit_bytes,
                        const std::string& name) {
  const double voxels = double(size.x()) * double(size.y()) * double(size.z());
  const double bytes = voxels * double(kBytesPerVoxel) + distance_transform_scratch_bytes(size);
  if (bytes > double(limit_bytes) || size.maxCoeff() > (1 << 24)) {
    std::ostringstream message;
    message.precision(4);
    message << name << ": map of " << size.x() << " x " << size.y() << " x " << size.z()
            << " voxels at " << resolution << " m needs " << bytes / double(1 << 20)
            << " MiB, above the memory limit of " << double(limit_bytes) / double(1 << 20)
            << " MiB (crop the map or raise the limit)";
    throw Error(ErrorKind::kResourceLimit, message.str());
  }
}

VoxelGrid parse_movingai_3dmap(const std::string& text, const std::string& name,
                               std::int64_t memory_limit_bytes) {
  LineReader reader(text, name);
  std::string_view line;
  if (!reader.next(line)) bad(name, "file is empty");
  if (!line.starts_with("voxel")) bad(reader.where(), "expected header 'voxel X Y Z'");
  std::int64_t dims[3];
  if (!parse_ints(line.substr(5), dims, 3)) {
    bad(reader.where(), "bad header, expected 'voxel X Y Z' with three integers");
  }
  if (dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0 || dims[0] > (1 << 24) || dims[1] > (1 << 24) ||
      dims[2] > (1 << 24)) {
    bad(reader.where(), "grid size must be between 1 and 16777216 on every axis");
  }
  const Index3 size(static_cast<int>(dims[0]), static_cast<int>(dims[1]),
                    static_cast<int>(dims[2]));
  check_memory_limit(size, 1.0, memory_limit_bytes, name);
  // Voxel (x,y,z) is centred at world (x,y,z): the grid starts half a voxel below zero.
  VoxelGrid grid(size, 1.0, Eigen::Vector3d::Constant(-0.5), VoxelState::kFree);
  std::int64_t v[3];
  while (reader.next(line)) {
    if (!parse_ints(line, v, 3)) bad(reader.where(), "expected three integers 'x y z'");
    for (int a = 0; a < 3; ++a) {
      if (v[a] < 0 || v[a] >= dims[a]) {
        bad(reader.where(), "voxel (" + std::to_string(v[0]) + "," + std::to_string(v[1]) + "," +
                                std::to_string(v[2]) + ") lies outside the " +
                                std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " +
                                std::to_string(dims[2]) + " grid");
      }
    }
    grid.set_state(Index3(static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2])),
                   VoxelState::kOccupied);
  }
  return grid;
}

MapFormat detect_format(const std::filesystem::path& path) {
  return format_of(read_file(path), path.string());
}

namespace {

LoadedMap load_map_text(const std::string& text, const std::string& name,
                        const LoadOptions& options) {
  LoadedMap loaded;
  loaded.format = format_of(text, name);
  switch (loaded.format) {
    case MapFormat::kOctomapBinary:
      loaded.grid = load_octomap(text, true, options, name);
      break;
    case MapFormat::kOctomapFull:
      loaded.grid = load_octomap(text, false, options, name);
      break;
    case MapFormat::kMovingAi3d:
      loaded.grid = parse_movingai_3dmap(text, name, options.memory_limit_bytes);
      if (options.crop) loaded.grid = loaded.grid.cropped(*options.crop);
      break;
  }
  return loaded;
}

}  // namespace

LoadedMap load_map(const std::filesystem::path& path, const LoadOptions& options) {
  return load_map_text(read_file(path), path.string(), options);
}

LoadedMap load_map(std::istream& in, const std::string& name, const LoadOptions& options) {
  std::string text;
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) bad(name, "file is larger than 2 GiB");
  }
  if (in.bad()) throw Error(ErrorKind::kIo, name + ": read failed");
  return load_map_text(text, name, options);
}

void write_octomap_binary(const VoxelGrid& grid, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": cannot open for writing");
  write_octomap(grid, out, true);
  out.close();
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": write failed");
}

void write_octomap(const VoxelGrid& grid, std::ostream& out, bool binary) {
  const double res = grid.resolution();
  Eigen::Vector3i key_origin;
  for (int a = 0; a < 3; ++a) {
    const double k = grid.origin()[a] / res;
    if (std::abs(k - std::round(k)) > 1e-6) {
      throw Error(ErrorKind::kBadInput,
                  "cannot write .bt: the grid origin is not a multiple of its resolution");
    }
    key_origin[a] = static_cast<int>(std::round(k)) + kKeyOffset;
    if (key_origin[a] < 0 || key_origin[a] + grid.size()[a] > 2 * kKeyOffset) {
      throw Error(ErrorKind::kBadInput, "cannot write .bt: the grid exceeds OctoMap's key range");
    }
  }
  octomap::OcTree tree(res);
  const float occupied = tree.getClampingThresMaxLog();
  const float free = tree.getClampingThresMinLog();
  for (int z = 0; z < grid.size().z(); ++z) {
    for (int y = 0; y < grid.size().y(); ++y) {
      for (int x = 0; x < grid.size().x(); ++x) {
        const VoxelState s = grid.state(Index3(x, y, z));
        if (s == VoxelState::kUnknown) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(key_origin.x() + x),
                                     static_cast<octomap::key_type>(key_origin.y() + y),
                                     static_cast<octomap::key_type>(key_origin.z() + z));
        tree.setNodeValue(key, s == VoxelState::kOccupied ? occupied : free, true);
      }
    }
  }
  tree.updateInnerOccupancy();
  tree.prune();
  if (!binary) {  // .ot: liboctomap's full format (log-odds per node)
    const SilenceOctomap quiet;
    tree.write(out);
    if (!out) throw Error(ErrorKind::kIo, "OctoMap .ot stream: write failed");
    return;
  }
  // The header and node stream of liboctomap's writeBinary, written here because liboctomap
  // prints progress to stderr while writing.
  out << kBinaryMagic << "\n# written by mavnav\nid OcTree\nsize " << tree.size() << "\nres "
      << tree.getResolution() << "\ndata\n";
  if (tree.getRoot() != nullptr) write_binary_node(tree, tree.getRoot(), out);
  if (!out) throw Error(ErrorKind::kIo, "OctoMap .bt stream: write failed");
}

}  // namespace mavnav::map
