// A phase's narrow band: the vertices near its boundary, in BFS order, with phi on them. The bands, their
// reinitialisation and the projection (flow_bands.cpp) are the same for every time-stepping scheme; each scheme keeps
// its own operators and work arrays per band (flow_scheme.h).
#pragma once

#include <vector>

#include "segrefine/types.h"

namespace segrefine {

struct FlowBand {
  int phase = 0;
  std::vector<int> vertices;  // BFS order from the boundary: depth never decreases
  std::vector<int> depth;
  int updated_rows = 0;  // vertices[0, updated_rows) are within band_rings - 2: phi evolves there
  // Rows the step evolves (all updated rows unless the scheme steps rows apart: then a row where only this phase
  // and a lower one meet is evolved by the lower one alone, `mirrored`, and a held row (FlowConstraints) is not
  // evolved), and the normal speed per updated row of the area terms (nu g of the balloon plus the fidelity).
  std::vector<int> evolved;
  Vector balloon_rate;
  struct Mirror {
    int row, band, local;  // phi(row) = -bands[band].phi(local) after every step
  };
  std::vector<Mirror> mirrored;
  Vector phi;
};

}  // namespace segrefine
