//! dmis
