#pragma once
// Reading an SVG document back in tests: its elements of one name and their attributes (string search:
// std::regex recurses per character and overflows the stack on a long points attribute).
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace mrvs::test {

/// Every element `<name ...>` of the document, as its text up to the closing '>'.
inline std::vector<std::string> SvgElements(const std::string& svg, const std::string& name) {
  std::vector<std::string> out;
  const std::string open = "<" + name + " ";
  for (size_t at = svg.find(open); at != std::string::npos; at = svg.find(open, at + 1)) {
    const size_t end = svg.find('>', at);
    out.push_back(svg.substr(at, end == std::string::npos ? std::string::npos : end - at + 1));
  }
  return out;
}

/// The value of attribute `attr` of an element ("" when it has none).
inline std::string SvgAttr(const std::string& element, const std::string& attr) {
  const std::string key = " " + attr + "=\"";
  const size_t at = element.find(key);
  if (at == std::string::npos) return "";
  const size_t begin = at + key.size();
  return element.substr(begin, element.find('"', begin) - begin);
}

/// The points of a polyline element.
inline std::vector<std::pair<double, double>> SvgPoints(const std::string& polyline) {
  std::vector<std::pair<double, double>> points;
  std::istringstream in(SvgAttr(polyline, "points"));
  double x, y;
  char comma;
  while (in >> x >> comma >> y) points.emplace_back(x, y);
  return points;
}

/// An axes' frame: the rect drawn with a black stroke and no fill, in the document's pixels.
struct SvgFrame {
  double x, y, w, h;
};

/// The frames of every axes of the figure, in order.
inline std::vector<SvgFrame> SvgFrames(const std::string& svg) {
  std::vector<SvgFrame> frames;
  for (const std::string& r : SvgElements(svg, "rect"))
    if (SvgAttr(r, "stroke") == "black" && SvgAttr(r, "fill") == "none")
      frames.push_back({std::stod(SvgAttr(r, "x")), std::stod(SvgAttr(r, "y")), std::stod(SvgAttr(r, "width")),
                        std::stod(SvgAttr(r, "height"))});
  return frames;
}

}  // namespace mrvs::test
