.param deep=42
