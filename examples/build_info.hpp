#pragma once
// The commit the examples were built from (git describe --always --dirty; "unknown" outside a
// git checkout), generated at build time by cmake/lirfGitCommit.cmake.
const char* lirf_examples_commit();
