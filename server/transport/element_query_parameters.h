// The query string of GET /datasets/{name}/elements (protocol/openapi.yaml) read into an
// ElementQuery: offset, limit, sort, order, min_length, max_length, min_scalar_difference,
// max_scalar_difference, each checked and named in its error.
#pragma once

#include "server/domain/element_query.h"
#include "server/transport/url_values.h"

namespace de {

ElementQuery parse_element_query(const QueryParameters& params);
// Only the filters (GET /datasets/{name}/element-statistics): min_length, max_length,
// min_scalar_difference, max_scalar_difference.
ElementFilters parse_element_filters(const QueryParameters& params);

}  // namespace de
