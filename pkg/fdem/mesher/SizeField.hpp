// The size bound of a graded mesh as a function of position, h(x): `base` outside every
// axis-aligned box (closed: a point on a side is inside), the smallest bound of the boxes holding x
// inside them, and, with a finite gradation g, at most bound_i + g dist(x, box_i) for every box
// (the small bounds spread with slope g; g = inf: a piecewise-constant field). Lengths in metres.
// Bad values throw std::invalid_argument naming the value and the box ("size_regions[i]").
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include "mesher/FormatNumber.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdem::mesher {

// An axis-aligned box of a graded mesh and its size bound.
struct SizeBox {
	double xmin, ymin, xmax, ymax, h;
};

// Box `index` of size_regions from its four numbers (xmin, ymin, xmax, ymax) and its bound.
inline SizeBox checkedSizeBox(const std::vector<double>& box, double h, std::size_t index)
{
	const std::string name = "size_regions[" + std::to_string(index) + "]";
	if (box.size() != 4)
		throw std::invalid_argument(name + ": the box must be (xmin, ymin, xmax, ymax), got " + std::to_string(box.size()) + " numbers");
	for (double v : box)
		if (!std::isfinite(v)) throw std::invalid_argument(name + ": the box has a non-finite coordinate " + reprDouble(v));
	if (!(box[0] < box[2]) || !(box[1] < box[3]))
		throw std::invalid_argument(name + ": the box needs xmin < xmax and ymin < ymax, got (" + reprDouble(box[0]) + ", "
		                            + reprDouble(box[1]) + ", " + reprDouble(box[2]) + ", " + reprDouble(box[3]) + ")");
	if (!std::isfinite(h) || !(h > 0))
		throw std::invalid_argument(name + ": the size must be a positive finite length, got " + reprDouble(h));
	return { box[0], box[1], box[2], box[3], h };
}

inline void checkGradation(double gradation)
{
	if (std::isnan(gradation) || !(gradation > 0))
		throw std::invalid_argument("gradation must be a positive length ratio (inf: none), got " + reprDouble(gradation));
}

struct SizeField {
	double               base = 0;                                        // bound outside every box
	std::vector<SizeBox> regions;                                         // empty: the uniform bound `base`
	double               gradation = std::numeric_limits<double>::infinity(); // inf: no spreading

	bool uniform() const { return regions.empty(); }

	double at(double x, double y) const
	{
		double inside = std::numeric_limits<double>::infinity();
		for (const auto& r : regions)
			if (x >= r.xmin && x <= r.xmax && y >= r.ymin && y <= r.ymax) inside = std::min(inside, r.h);
		double h = std::isinf(inside) ? base : inside;
		if (std::isfinite(gradation))
			for (const auto& r : regions) {
				const double dx = std::max({ r.xmin - x, 0.0, x - r.xmax }), dy = std::max({ r.ymin - y, 0.0, y - r.ymax });
				h = std::min(h, r.h + gradation * std::hypot(dx, dy));
			}
		return h;
	}
};

} // namespace fdem::mesher
