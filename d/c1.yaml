base: c2.yaml
