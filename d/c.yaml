base: plan
