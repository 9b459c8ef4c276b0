name: deploy

# main is production: remote migrations first, then the Worker with its static assets. The token is
# given only to the steps that call Cloudflare; without the secrets the job skips with a notice.
on:
  push:
    branches: [main]

permissions:
  contents: read

concurrency:
  group: production
  cancel-in-progress: false

jobs:
  deploy:
    runs-on: ubuntu-latest
    timeout-minutes: 15
    environment: production
    env:
      HAS_TOKEN: ${{ secrets.CLOUDFLARE_API_TOKEN != '' && secrets.CLOUDFLARE_ACCOUNT_ID != '' }}
      WRANGLER_SEND_METRICS: "false"
      ASTRO_TELEMETRY_DISABLED: "1"
    steps:
      - name: No deployment without its secrets
        if: env.HAS_TOKEN != 'true'
        run: echo "::notice title=No deployment::Set CLOUDFLARE_API_TOKEN and CLOUDFLARE_ACCOUNT_ID in the production environment to deploy main."
      - if: env.HAS_TOKEN == 'true'
        uses: actions/checkout@11bd71901bbe5b1630ceea73d27597364c9af683 # v4.2.2
        with:
          persist-credentials: false
      - if: env.HAS_TOKEN == 'true'
        uses: actions/setup-node@49933ea5288caeca8642d1e84afbd3f7d6820020 # v4.4.0
        with:
          node-version: 20
          cache: npm
      - if: env.HAS_TOKEN == 'true'
        run: npm ci --no-audit --no-fund
      - if: env.HAS_TOKEN == 'true'
        run: npm run build
      - name: Apply migrations to the production database
        if: env.HAS_TOKEN == 'true'
        run: npx wrangler d1 migrations apply DB --remote --env production
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
      - name: Deploy
        if: env.HAS_TOKEN == 'true'
        run: npx wrangler deploy --env production
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
