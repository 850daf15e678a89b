base: c1.yaml
