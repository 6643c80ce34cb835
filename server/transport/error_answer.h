// The one mapping from what a request failed with to the HTTP answer: the status, and the field
// and message of the JSON error body (protocol/cpp/responses.h: error_body). Domain errors by
// kind, a RequestError from the protocol's parsers is 400, a .dee file failing while read is
// 422 naming "dataset", and anything else is 500.
#pragma once

#include <exception>
#include <string>

#include "server/domain/domain_errors.h"

namespace de {

struct ErrorAnswer {
  int status = 500;
  std::string field;
  std::string message;
};

int http_status(DomainError::Kind kind);
ErrorAnswer error_answer(const std::exception& e);

}  // namespace de
