"""The robots' network stack: the range-limited radio and the virtual stigmergy over it."""
