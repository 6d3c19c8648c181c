#include "navgraph/log/mcap.hpp"

// Implemented with the MCAP writer/reader (sensors-and-logs issue).
