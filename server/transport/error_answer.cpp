#include "server/transport/error_answer.h"

#include "core/geometry/dee_file.h"
#include "protocol/cpp/json_fields.h"

#include <iostream>

namespace de {

int http_status(DomainError::Kind kind) {
  switch (kind) {
    case DomainError::Kind::not_found: return 404;
    case DomainError::Kind::invalid_field: return 422;
    case DomainError::Kind::too_large: return 413;
    case DomainError::Kind::busy: return 429;
    case DomainError::Kind::conflict: return 409;
    case DomainError::Kind::unavailable: return 503;
    case DomainError::Kind::internal: return 500;
  }
  return 500;
}

ErrorAnswer error_answer(const std::exception& e) {
  if (const auto* d = dynamic_cast<const DomainError*>(&e)) return {http_status(d->kind()), d->field(), d->text()};
  if (const auto* r = dynamic_cast<const RequestError*>(&e)) return {400, r->field(), r->text()};
  if (dynamic_cast<const DeeError*>(&e)) return {422, "dataset", e.what()};
  // Anything else is the server's fault: its text stays in the log, out of the answer.
  std::cerr << "de-server: internal error: " << e.what() << "\n";
  return {500, "", "internal error"};
}

}  // namespace de
