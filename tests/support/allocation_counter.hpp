#pragma once
// Heap allocations made so far by this test executable: link allocation_counter.cpp (it
// replaces the global operator new) and compare the count around a call to prove it allocates
// nothing.
long heap_allocations();
