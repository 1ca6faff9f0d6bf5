// Step 1 (paper 3.1): a sparse voxel grid over a cloud. Each voxel knows its
// integer coordinates, the indices of its points and its mean colour. Voxels
// are indexed by column: (x, y) gives the column's voxels sorted by z, so
// the 26 neighbours are nine column look-ups, not 26 voxel ones, and a look
// past a depth gap along z reads the same columns. Where the columns fill
// their (x, y) box well enough, a table over the box finds them (the nine
// columns of a look-up lie in three runs of it, mostly cached from the
// voxel before); else a hash of (x, y).
// All grids share the origin (0,0,0), so a dense voxel lies inside the sparse
// voxel that contains its centre.
//
// Voxel ids are in first-seen order (the voxel of the lowest point index
// first) and each voxel's points are in index order, so every step after this
// one sees the same ids whatever the cloud's layout.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint {

class VoxelGrid {
 public:
  VoxelGrid() = default;
  // Voxelizes the finite points of `cloud` (or, with `point_subset`, only those
  // indices). Voxels with fewer than `min_points` points are dropped. Points
  // whose voxel coordinate would not fit (|coordinate| / size >= 2^20) are
  // skipped and counted in skippedPoints().
  // Points with z beyond `max_range` are left out (and not counted skipped).
  // `numbering` picks how voxels are found (Auto: a radix sort of packed
  // keys when they fit in 64 bits, else a hash table); the grid is the same.
  enum class Numbering { Auto, Sort, Hash };
  // Fewest points a voxel keeps: `near`, and `far` for a voxel whose centre
  // lies farther than `far_from` along z (as center(v).z() > far_from): one
  // view's depth noise grows with range, and where it outgrows a voxel a
  // surface's voxels hold a point each (the detector's far steps). An int is
  // one count for every voxel.
  struct MinPoints {
    MinPoints(int count) : near(count), far(count) {}  // NOLINT(google-explicit-constructor): one count everywhere
    MinPoints(int near_count, float far_from_z, int far_count)
        : near(near_count), far(far_count), far_from(far_from_z) {}
    bool uniform() const { return near == far; }
    int near, far;
    float far_from = std::numeric_limits<float>::infinity();
  };
  static VoxelGrid build(const Cloud& cloud, float voxel_size, const MinPoints& min_points,
                         const std::vector<int>* point_subset = nullptr,
                         float max_range = std::numeric_limits<float>::infinity(),
                         Numbering numbering = Numbering::Auto);

  float voxelSize() const { return size_; }
  int size() const { return static_cast<int>(coords_.size()); }
  bool empty() const { return coords_.empty(); }
  const Eigen::Vector3i& coord(int v) const { return coords_[v]; }
  Eigen::Vector3f center(int v) const { return (coords_[v].cast<float>().array() + 0.5f) * size_; }
  const Eigen::Vector3f& centroid(int v) const { return centroids_[v]; }  // mean of its points
  const Rgb& meanColor(int v) const { return colors_[v]; }
  const std::vector<Rgb>& meanColors() const { return colors_; }  // by voxel
  int pointCount(int v) const { return offsets_[v + 1] - offsets_[v]; }
  const int* pointsBegin(int v) const { return indices_.data() + offsets_[v]; }
  const int* pointsEnd(int v) const { return indices_.data() + offsets_[v + 1]; }
  std::size_t skippedPoints() const { return skipped_; }
  bool columnsInBox() const { return !box_columns_.empty(); }  // which column index (tests)

  // Index of the voxel at integer coordinates `c`, or -1.
  int find(const Eigen::Vector3i& c) const {
    const CellSpan column = columnAt(c.x(), c.y());
    const Cell* cell = firstAtOrAbove(column, c.z());
    return cell != column.end && cell->z == c.z() ? cell->id : -1;
  }
  // Calls f(index) for each voxel with lo <= coordinates < hi, in order of
  // z, then y, then x (as find() over the box would give them), each column
  // looked up once instead of once per voxel of the box.
  template <class F>
  void forEachInBox(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi, F&& f) const {
    const int nx = hi.x() - lo.x(), ny = hi.y() - lo.y();
    if (nx <= 0 || ny <= 0 || hi.z() <= lo.z()) return;
    if (nx * ny > kBoxColumnsAtOnce) {  // a larger box than a dense voxel's share of a sparse one: voxel by voxel
      for (int z = lo.z(); z < hi.z(); ++z)
        for (int y = lo.y(); y < hi.y(); ++y)
          for (int x = lo.x(); x < hi.x(); ++x)
            if (const int v = find(Eigen::Vector3i(x, y, z)); v >= 0) f(v);
      return;
    }
    CellSpan columns[kBoxColumnsAtOnce];  // each a cursor at its next voxel
    int k = 0;
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int x = lo.x(); x < hi.x(); ++x, ++k) {
        columns[k] = columnAt(x, y);
        columns[k].begin = firstAtOrAbove(columns[k], lo.z());
      }
    for (int z = lo.z(); z < hi.z(); ++z)
      for (k = 0; k < nx * ny; ++k)
        if (columns[k].begin != columns[k].end && columns[k].begin->z == z) f((columns[k].begin++)->id);
  }
  // Voxel holding metric position `p`, or -1.
  int findPoint(const Eigen::Vector3f& p) const;
  Eigen::Vector3i coordOf(const Eigen::Vector3f& p) const;

  // Calls f(neighbour_index) for each existing voxel among the 26 neighbours,
  // in order of dz, then dy, then dx.
  template <class F>
  void forEachNeighbour(int v, F&& f) const {
    const Eigen::Vector3i c = coords_[v];
    CellSpan columns[kNeighbourColumns];
    neighbourColumns(c, columns);
    for (CellSpan& column : columns) column.begin = firstAtOrAbove(column, c.z() - 1);
    // Each column's cursor walks up its voxels as dz does.
    for (int dz = -1; dz <= 1; ++dz)
      for (int k = 0; k < kNeighbourColumns; ++k) {
        CellSpan& column = columns[k];
        if (column.begin == column.end || column.begin->z != c.z() + dz) continue;
        if (dz != 0 || k != kOwnColumn) f(column.begin->id);
        ++column.begin;
      }
  }
  std::vector<int> neighbours(int v) const;

  // The 26 neighbours, plus voxels across a depth gap: from one view, a
  // surface seen just beside another but further along the line of sight
  // (grid z, the camera's view axis) is often joined to it behind what the
  // camera sees, as a peduncle leaving the back of a fruit. For each of the
  // nine columns (dx, dy) whose three direct voxels (dz = -1..1) are all
  // empty, the nearest voxel within `depth_steps` further along z on either
  // side counts as a neighbour. depth_steps = 0 is the plain 26-neighbourhood.
  // Order: column by column (dy, then dx), each column's direct voxels by z,
  // then the one below the gap before the one above it.
  template <class F>
  void forEachBridgedNeighbour(int v, int depth_steps, F&& f) const {
    forEachBridgedNeighbourAt(v, depth_steps, [&](int id, int /*z*/) { f(id); });
  }
  // The same, f(neighbour_index, its grid z): the z from the column walked,
  // not a look-up of the neighbour's coordinates.
  template <class F>
  void forEachBridgedNeighbourAt(int v, int depth_steps, F&& f) const {
    const Eigen::Vector3i c = coords_[v];
    CellSpan columns[kNeighbourColumns];
    neighbourColumns(c, columns);
    for (int k = 0; k < kNeighbourColumns; ++k) {
      const CellSpan& column = columns[k];
      const Cell* const low = firstAtOrAbove(column, c.z() - 1);
      const Cell* high = low;  // past the direct voxels
      bool direct = false;
      for (; high != column.end && high->z <= c.z() + 1; ++high) {
        if (k == kOwnColumn && high->z == c.z()) continue;
        direct = true;
        f(high->id, high->z);
      }
      if (direct || depth_steps <= 0) continue;
      if (low != column.begin && low[-1].z >= c.z() - 1 - depth_steps) f(low[-1].id, low[-1].z);
      if (high != column.end && high->z <= c.z() + 1 + depth_steps) f(high->id, high->z);
    }
  }

  static constexpr int kCoordLimit = 1 << 20;
  // forEachInBox's most columns at once: a dense voxel's share of a sparse
  // one is 5 or 6 a side (2.5 mm in 12 mm).
  static constexpr int kBoxColumnsAtOnce = 64;

 private:
  static constexpr int kBits = 21;
  // x, y, z biased into 21 bits each; a valid key never has bit 63 set.
  static std::uint64_t pack(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + kCoordLimit) << (2 * kBits)) |
           (static_cast<std::uint64_t>(c.y() + kCoordLimit) << kBits) | static_cast<std::uint64_t>(c.z() + kCoordLimit);
  }
  static Eigen::Vector3i unpack(std::uint64_t key) {
    constexpr std::uint64_t m = (1u << kBits) - 1;
    return Eigen::Vector3i(static_cast<int>((key >> (2 * kBits)) & m) - kCoordLimit,
                           static_cast<int>((key >> kBits) & m) - kCoordLimit, static_cast<int>(key & m) - kCoordLimit);
  }
  static std::uint64_t columnKeyOf(std::uint64_t voxel_key) { return voxel_key >> kBits; }  // x and y

  // A voxel of a column: its z and its id. A column's cells are sorted by z.
  struct Cell {
    int z;
    int id;
  };
  struct CellSpan {
    const Cell* begin;
    const Cell* end;
  };
  // Open addressing with linear probing over column keys: one 16-byte slot
  // per probe, and Fibonacci hashing so neighbouring keys (which differ in
  // their low bits only) land on unrelated slots.
  struct Column {
    std::uint64_t key;
    std::uint32_t first, count;  // into cells_
  };
  static constexpr std::uint64_t kEmptyKey = ~0ULL;
  // The table over the columns' (x, y) box, x-major (a column's neighbours
  // at dy = -1..1 side by side); an empty column has count 0. Used when the
  // box has at most kBoxCellsPerColumn cells a column: 8 bytes a cell, so at
  // most 64 bytes a column against the hash's 32 (on the real frames' and
  // table1's grids around the clusters the box holds 2 to 8 cells a column;
  // a whole-cloud grid with a far background may hold hundreds).
  struct BoxColumn {
    std::uint32_t first, count;  // into cells_
  };
  static constexpr std::uint64_t kBoxCellsPerColumn = 8;
  static std::size_t slotOf(std::uint64_t key, int shift) {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift);
  }
  CellSpan columnAt(int x, int y) const {
    if (!box_columns_.empty()) {
      // Unsigned: a coordinate below the box wraps past its end (and any int is safe).
      const std::uint32_t bx = static_cast<std::uint32_t>(x) - static_cast<std::uint32_t>(box_x_),
                          by = static_cast<std::uint32_t>(y) - static_cast<std::uint32_t>(box_y_);
      if (bx >= box_width_ || by >= box_height_) return {nullptr, nullptr};
      const BoxColumn& column = box_columns_[static_cast<std::size_t>(bx) * box_height_ + by];
      return {cells_.data() + column.first, cells_.data() + column.first + column.count};
    }
    if (columns_.empty() || x < -kCoordLimit || x >= kCoordLimit || y < -kCoordLimit || y >= kCoordLimit)
      return {nullptr, nullptr};
    const std::uint64_t key =
        (static_cast<std::uint64_t>(x + kCoordLimit) << kBits) | static_cast<std::uint64_t>(y + kCoordLimit);
    const std::size_t mask = columns_.size() - 1;
    for (std::size_t s = slotOf(key, column_shift_);; s = (s + 1) & mask) {
      const Column& column = columns_[s];
      if (column.key == key) return {cells_.data() + column.first, cells_.data() + column.first + column.count};
      if (column.key == kEmptyKey) return {nullptr, nullptr};
    }
  }
  // The first cell of `column` at z or above (its end if none). Columns are
  // short (one surface per line of sight, mostly), so a linear walk.
  static const Cell* firstAtOrAbove(const CellSpan& column, int z) {
    const Cell* cell = column.begin;
    while (cell != column.end && cell->z < z) ++cell;
    return cell;
  }
  // The nine columns (dx, dy in -1..1) around c, dy-major.
  static constexpr int kNeighbourColumns = 9;
  static constexpr int kOwnColumn = 4;  // dx = dy = 0
  void neighbourColumns(const Eigen::Vector3i& c, CellSpan* columns) const {
    // Within the box table, the nine are three runs of three cells read
    // directly: one bounds check for all, where columnAt has one each (the
    // far steps list the neighbours of some 24 thousand voxels a frame).
    const std::uint32_t bx = static_cast<std::uint32_t>(c.x()) - 1u - static_cast<std::uint32_t>(box_x_),
                        by = static_cast<std::uint32_t>(c.y()) - 1u - static_cast<std::uint32_t>(box_y_);
    if (!box_columns_.empty() && box_width_ >= 3 && box_height_ >= 3 && bx <= box_width_ - 3 && by <= box_height_ - 3) {
      const BoxColumn* const corner = box_columns_.data() + static_cast<std::size_t>(bx) * box_height_ + by;
      for (std::uint32_t dy = 0; dy < 3; ++dy)
        for (std::uint32_t dx = 0; dx < 3; ++dx) {
          const BoxColumn& column = corner[dx * box_height_ + dy];
          *columns++ = {cells_.data() + column.first, cells_.data() + column.first + column.count};
        }
      return;
    }
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) *columns++ = columnAt(c.x() + dx, c.y() + dy);
  }
  // Column index over cells_, already filled in key order (x, y, z) for the
  // voxels whose packed keys are `sorted_keys`.
  void indexColumns(const std::uint64_t* sorted_keys, std::size_t n);
  // The box table instead of the hash, if the box is small enough (else false, nothing set).
  bool indexColumnsInBox(const std::uint64_t* sorted_keys, std::size_t n, std::size_t column_count);
  // The two ways to number the voxels (voxel_grid_build_sort.cpp, voxel_grid_build_hash.cpp); both give the
  // same grid.
  static bool buildBySort(VoxelGrid& grid, const Cloud& cloud, const MinPoints& min_points, const int* subset,
                          std::size_t n, float max_range);
  static void buildByHash(VoxelGrid& grid, const Cloud& cloud, const MinPoints& min_points, const int* subset,
                          std::size_t n, float max_range);
  // The fewest points a voxel at grid z `z` keeps.
  int minPointsAt(const MinPoints& min_points, int z) const {
    return (static_cast<float>(z) + 0.5f) * size_ > min_points.far_from ? min_points.far : min_points.near;
  }
  void fillPointsAndMeans(const Cloud& cloud);
  float size_ = 0.f;
  std::vector<Eigen::Vector3i> coords_;
  std::vector<Eigen::Vector3f> centroids_;
  std::vector<Rgb> colors_;
  std::vector<int> offsets_{0};  // CSR into indices_
  std::vector<int> indices_;
  std::vector<Cell> cells_;             // by column, each column by z
  std::vector<Column> columns_;         // power-of-two size, at most half full; empty with the box table
  int column_shift_ = 64;               // 64 - log2(columns_.size())
  std::vector<BoxColumn> box_columns_;  // empty with the hash
  int box_x_ = 0, box_y_ = 0;           // the box's lowest x and y
  std::uint32_t box_width_ = 0, box_height_ = 0;
  std::size_t skipped_ = 0;
};

}  // namespace cutpoint
