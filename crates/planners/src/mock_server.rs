//! Mock server (placeholder).
