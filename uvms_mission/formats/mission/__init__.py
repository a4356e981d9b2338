"""Mission files: schema, loader with located errors, compiler."""
