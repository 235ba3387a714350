# The pitcher a model, trajectory or analysis belongs to (pitch_model/core/pitcher_identity.py).
float64 height               # m
float64 body_mass            # kg, without the ball
string data_digest           # hex SHA-256 of pitcher.yaml, muscles.yaml and muscle_geometry.yaml
