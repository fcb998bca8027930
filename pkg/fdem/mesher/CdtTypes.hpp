// The CGAL constrained Delaunay triangulation the mesher works on, and the rings of a domain.
// Conventions: exact predicates with double coordinates; a vertex's info is its output index
// (-1: not in the output), a face's info its nesting depth (0: the unbounded component, +1 for
// every ring crossed). A domain is a list of rings: ring 0 the outer boundary, ring k >= 1 hole k-1;
// a ring lists its vertices once (no closing vertex), in either orientation.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "mesher/FormatNumber.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace fdem::mesher {

using K     = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vbi   = CGAL::Triangulation_vertex_base_with_info_2<std::int64_t, K>;
using Vb    = CGAL::Delaunay_mesh_vertex_base_2<K, Vbi>;
using Fb    = CGAL::Triangulation_face_base_with_info_2<int, K, CGAL::Delaunay_mesh_face_base_2<K>>;
using Tds   = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt   = CGAL::Constrained_Delaunay_triangulation_2<K, Tds>; // default tag: crossing constraints throw
using Point = K::Point_2;
using VH    = Cdt::Vertex_handle;
using FH    = Cdt::Face_handle;
using Ring  = std::vector<Point>;

inline std::string ringName(std::size_t r) { return r == 0 ? std::string("outer boundary") : "hole " + std::to_string(r - 1); }

inline std::string reprPoint(const Point& p) { return "(" + reprDouble(p.x()) + ", " + reprDouble(p.y()) + ")"; }

} // namespace fdem::mesher
