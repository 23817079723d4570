//! TODO: static server
