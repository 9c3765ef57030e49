"""The bundled RAIN network, trainer (`rain_model.fit`) and policy."""
