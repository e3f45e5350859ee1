//! See SPEC.md; filled in by its issue.
