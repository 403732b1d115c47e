#pragma once
// How much memory a command or a reader may plan to use. Readers and commands estimate what an
// output will need before making it and refuse above this, so a typo (--fps 3e6, --seconds 1e7)
// or a crafted file (a glTF key at 66,666 s) is an error naming the cause, not the kernel's OOM
// killer or std::bad_alloc.
#include <string>

namespace segue {

// Bytes: SEGUE_MEMORY_LIMIT (in GB) when set, else three quarters of the least of the machine's
// physical memory, this process's address-space limit (ulimit -v, RLIMIT_AS) and its control
// group's limit (cgroup v2 memory.max, v1 memory.limit_in_bytes). Read once per call: a few
// small files.
double memory_budget_bytes();

// "" when `bytes` fits the budget, else `what` would need about N GB, more than the M this
// machine allows (and how to raise it).
std::string memory_problem(double bytes, const std::string& what);

}  // namespace segue
