// Text of a double exactly as Python's repr() writes it (shortest round-trip digits; positional
// notation for decimal exponents -4 <= e < 16, with ".0" on integral values; scientific otherwise,
// with a two-digit signed exponent), so that the mesher's error messages read like Python's.
// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace fdem::mesher {

inline std::string reprDouble(double v)
{
	if (std::isnan(v)) return "nan";
	if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
	char       buf[64];
	const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific); // shortest: d.ddde[+-]xx
	std::string s(buf, res.ptr);
	std::string sign;
	if (s[0] == '-') {
		sign = "-";
		s.erase(0, 1);
	}
	const auto  e      = s.find('e');
	const int   exp10  = std::atoi(s.c_str() + e + 1);
	std::string digits = s.substr(0, e);
	if (digits.size() > 1) digits.erase(1, 1); // drop the decimal point
	if (exp10 < -4 || exp10 >= 16) {
		std::string mant = digits.substr(0, 1) + (digits.size() > 1 ? "." + digits.substr(1) : "");
		std::string ex   = std::to_string(std::abs(exp10));
		return sign + mant + (exp10 < 0 ? "e-" : "e+") + (ex.size() < 2 ? "0" : "") + ex;
	}
	if (exp10 < 0) return sign + "0." + std::string(static_cast<std::size_t>(-exp10 - 1), '0') + digits;
	const auto point = static_cast<std::size_t>(exp10 + 1); // digits before the decimal point
	if (digits.size() <= point) return sign + digits + std::string(point - digits.size(), '0') + ".0";
	return sign + digits.substr(0, point) + "." + digits.substr(point);
}

} // namespace fdem::mesher
