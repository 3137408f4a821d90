#include "bench_util.h"

#include <cstdio>

#include "file_util.h"

namespace gs::bench {

std::string fixed(double v, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

void Report::print() const {
  std::vector<size_t> width(columns.size());
  for (size_t c = 0; c < columns.size(); ++c) {
    width[c] = columns[c].size();
    for (const auto& row : rows)
      width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text = "|";
    for (size_t c = 0; c < cells.size(); ++c)
      text += " " + cells[c] + std::string(width[c] - cells[c].size(), ' ') + " |";
    std::printf("%s\n", text.c_str());
  };
  line(columns);
  std::string rule = "|";
  for (size_t w : width)
    rule += std::string(w + 2, '-') + "|";
  std::printf("%s\n", rule.c_str());
  for (const auto& row : rows)
    line(row);
  std::fflush(stdout);
}

void Report::writeJson(const std::string& path) const {
  std::string text = json.dump(2) + "\n";
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
  std::printf("wrote %s\n", path.c_str());
}

} // namespace gs::bench
