// Job ids: 128 bits from OpenSSL's CSPRNG as 32 hex digits, which no one can guess from another.
// Both job stores (server/memory_job_store, server/redis_job_store) take their ids from here.
#pragma once

#include <string>

namespace swatchd::server {

// Empty when the CSPRNG fails (the store then refuses the job).
std::string new_job_id();

}  // namespace swatchd::server
