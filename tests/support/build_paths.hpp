// Where this build put what the tests run or read: the source tree, the swatchd binary and the
// fake worker. The paths live in one object (build_paths.cpp), so no other test object depends
// on where the tree was checked out, and ccache can share them between checkouts.
#pragma once

namespace swatchd::test {

const char* source_dir();
const char* swatchd_binary();
const char* fake_worker_binary();

}  // namespace swatchd::test
