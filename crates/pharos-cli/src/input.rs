//! Reading point sets for the command line: file bytes → gls-core formats → PointSet.
