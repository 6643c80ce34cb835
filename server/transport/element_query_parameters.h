// The query string of GET /datasets/{name}/elements (protocol/openapi.yaml) read into an
// ElementQuery: offset, limit, sort, order, min_length, max_length, min_scalar_difference,
// max_scalar_difference, box (lo_x,lo_y,lo_z,hi_x,hi_y,hi_z) and slab (point_x,point_y,point_z,
// normal_x,normal_y,normal_z,thickness), each checked and named in its error.
#pragma once

#include "server/domain/element_query.h"
#include "server/transport/url_values.h"

namespace de {

ElementQuery parse_element_query(const QueryParameters& params);
// Only the filters (GET /datasets/{name}/element-statistics): min_length, max_length,
// min_scalar_difference, max_scalar_difference, box, slab.
ElementFilters parse_element_filters(const QueryParameters& params);

}  // namespace de
