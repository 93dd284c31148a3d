#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

/// Checks the header of a PLY file before PCL reads it: PCL 1.13 terminates the process
/// (std::length_error inside its parser's callbacks) on an element count it cannot allocate.
/// Requires "ply", a known format line, elements with whole-number counts (vertices at most
/// `max_points`, faces at most 4 * max_points, others at most max_points), known property
/// types, properties only after an element, list properties only in the face (and PCL's
/// range_grid) element (PCL asserts on a list among the vertex properties), and "end_header";
/// and that the file is at least as
/// long as the counts need (binary: the fixed-size properties and the list counts; ascii: two
/// characters per value). Throws InputError(path, ...) naming the line and the fix.
void CheckPlyHeader(const std::string& path, int64_t max_points);

/// Checks the header of an OFF file before CGAL reads it: CGAL's scanner converts the counts
/// through floating point (undefined behaviour for 10^33) and allocates what they claim.
/// Requires the OFF keyword (with Geomview's ST, C, N, 4 and n prefixes, optionally BINARY)
/// and three whole-number counts (vertices at most max_points, faces at most 4 * max_points),
/// and a file long enough for them. Throws InputError(path, ...).
void CheckOffHeader(const std::string& path, int64_t max_points);

/// An OFF mesh as read: vertices and faces (indices into the vertices).
struct OffMesh {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<int64_t>> faces;
};

/// Reads an ascii OFF file (Geomview's format, with the ST, C and N prefixes: the extra values
/// on vertex and face lines are ignored), after CheckOffHeader. Our own reader: CGAL's converts
/// every face's vertex count through floating point (undefined behaviour for a huge one).
/// Each vertex line needs three finite coordinates, each face line a whole vertex count from
/// 1 to 10^6 and that many indices below the vertex count. Binary, 4D and nOFF files are
/// refused with a message. Throws InputError(path, ...) naming the line.
OffMesh ReadOffFile(const std::string& path, int64_t max_points);

}  // namespace vantage
