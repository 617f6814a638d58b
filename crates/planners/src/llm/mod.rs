//! LLM planner (placeholder).
