"""The Khepera IV's on-board sensors and the avoidance predicate read from them."""
