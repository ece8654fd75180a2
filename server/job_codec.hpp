// A job's request, output and problem as bytes, for a job store shared by replicas of one build
// (server/redis_job_store): the wire codec of the worker protocol (server/wire_codec.hpp), so
// numbers are in host byte order and decoding never reads past its input.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "api/error.hpp"
#include "server/job_store.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

std::string encode_job_request(const SwatchRequest& request);
api::Expected<SwatchRequest> decode_job_request(std::string_view bytes);

std::string encode_job_output(const JobOutput& output);
api::Expected<JobOutput> decode_job_output(std::string_view bytes);

std::string encode_job_problem(const api::ApiError& error);
// nullopt when the bytes are not a problem this build wrote.
std::optional<api::ApiError> decode_job_problem(std::string_view bytes);

}  // namespace swatchd::server
