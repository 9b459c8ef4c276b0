import { defineConfig } from 'vitest/config';

// Unit tests of pure modules (site, worker logic, scripts) in plain Node.
export default defineConfig({
  test: {
    include: ['tests/unit/**/*.test.ts'],
    environment: 'node',
  },
});
