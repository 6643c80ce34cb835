// Each kind of failure gets its one HTTP status, and the field and text of the error body.
#include "server/transport/error_answer.h"

#include <gtest/gtest.h>

#include "core/geometry/dee_file.h"
#include "protocol/cpp/json_fields.h"
#include "protocol/cpp/responses.h"

namespace de {
namespace {

TEST(ErrorAnswer, DomainErrorsByKind) {
  EXPECT_EQ(error_answer(NotFound("dataset", "x")).status, 404);
  EXPECT_EQ(error_answer(InvalidField("dataset", "x")).status, 422);
  EXPECT_EQ(error_answer(TooLarge("width", "x")).status, 413);
  EXPECT_EQ(error_answer(Busy("sessions", "x")).status, 429);
  EXPECT_EQ(error_answer(Conflict("", "x")).status, 409);
  EXPECT_EQ(error_answer(Unavailable("", "x")).status, 503);
  EXPECT_EQ(error_answer(InternalFailure("", "x")).status, 500);
  const ErrorAnswer a = error_answer(NotFound("dataset", "no data set named 'q'"));
  EXPECT_EQ(a.field, "dataset");
  EXPECT_EQ(a.message, "dataset: no data set named 'q'");
  EXPECT_EQ(error_answer(Conflict("", "not yet")).message, "request: not yet");
  EXPECT_EQ(NotFound("dataset", "no data set named 'q'").message(), "no data set named 'q'");
}

TEST(ErrorAnswer, ParsingFileAndOtherErrors) {
  const ErrorAnswer r = error_answer(RequestError("camera.fovy", "expected a number"));
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.field, "camera.fovy");
  EXPECT_EQ(r.message, "camera.fovy: expected a number");
  const ErrorAnswer d = error_answer(DeeError("f.dee: bad checksum"));
  EXPECT_EQ(d.status, 422);
  EXPECT_EQ(d.field, "dataset");
  const ErrorAnswer o = error_answer(std::runtime_error("boom"));
  EXPECT_EQ(o.status, 500);
  EXPECT_EQ(o.field, "");
  EXPECT_EQ(o.message, "internal error") << "no exception text in an answer";
}

TEST(ErrorAnswer, BodyIsTheContractsShape) {
  EXPECT_EQ(error_body("token", "missing"), R"({"error":{"field":"token","message":"missing"}})");
}

}  // namespace
}  // namespace de
