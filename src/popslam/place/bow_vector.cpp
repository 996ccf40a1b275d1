#include "popslam/place/bow_vector.h"

#include <algorithm>

namespace popslam {

double l1_score(const BowVector& a, const BowVector& b) {
  double s = 0;
  auto i = a.entries.begin(), j = b.entries.begin();
  while (i != a.entries.end() && j != b.entries.end()) {
    if (i->word < j->word) {
      ++i;
    } else if (j->word < i->word) {
      ++j;
    } else {
      s += std::min(i->weight, j->weight);
      ++i;
      ++j;
    }
  }
  return s;
}

}  // namespace popslam
