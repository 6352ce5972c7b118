# benchmarks arrive with the controllers
