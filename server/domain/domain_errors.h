// Why the service cannot do what it was asked, by kind. Each error names the request field it is
// about ("" for the request as a whole), like a RequestError of the protocol's parsers, and its
// text reads the same way ("dataset: no data set named 'x'"). How a kind is answered (an HTTP
// status, a session's error message) is the transport's business, not the domain's.
#pragma once

#include <stdexcept>
#include <string>

namespace de {

class DomainError : public std::runtime_error {
 public:
  enum class Kind {
    not_found,      // what the field names does not exist
    invalid_field,  // it exists but cannot be used (a data set whose file cannot be read)
    too_large,      // over one of the server's limits
    busy,           // the server holds its maximum of sessions or jobs
    conflict,       // not possible in the current state (the archive of an unfinished job)
    unavailable,    // the server is shutting down
    internal,       // the server failed (a folder it cannot create)
  };

  DomainError(Kind kind, std::string field, std::string message)
      : std::runtime_error((field.empty() ? std::string("request") : field) + ": " + message), kind_(kind),
        field_(std::move(field)), message_(std::move(message)),
        text_((field_.empty() ? std::string("request") : field_) + ": " + message_) {}
  Kind kind() const { return kind_; }
  const std::string& field() const { return field_; }
  // The message without the field in front (what() has both).
  const std::string& message() const { return message_; }
  // what() as a std::string: the whole of it, where a NUL byte from outside ends what().
  const std::string& text() const { return text_; }

 private:
  Kind kind_;
  std::string field_, message_, text_;
};

// One class per kind, so that callers and tests can catch the one they mean.
template <DomainError::Kind K>
class DomainErrorOf : public DomainError {
 public:
  DomainErrorOf(std::string field, std::string message) : DomainError(K, std::move(field), std::move(message)) {}
};

using NotFound = DomainErrorOf<DomainError::Kind::not_found>;
using InvalidField = DomainErrorOf<DomainError::Kind::invalid_field>;
using TooLarge = DomainErrorOf<DomainError::Kind::too_large>;
using Busy = DomainErrorOf<DomainError::Kind::busy>;
using Conflict = DomainErrorOf<DomainError::Kind::conflict>;
using Unavailable = DomainErrorOf<DomainError::Kind::unavailable>;
using InternalFailure = DomainErrorOf<DomainError::Kind::internal>;

}  // namespace de
