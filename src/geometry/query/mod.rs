//! Exact, allocation-free geometric queries against a part.
