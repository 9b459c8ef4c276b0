name: preview

# Each pull request from this repository gets its own preview deployment: a D1 database of its
# own (tessera-pr-<number>, made at the first push, deleted when the pull request closes: see
# preview-cleanup.yml), its migrations applied there, the synthetic demo data and demo accounts
# seeded, then a Worker version with the alias pr-<number>, and one comment on the pull request
# that is updated at every push. The montage bucket is the preview one, shared.
#
# Hardening (security review):
# - the job runs only after approval: the `preview` GitHub environment must require reviewers;
# - it uses a token of its own, CLOUDFLARE_PREVIEW_API_TOKEN, limited to the preview Worker, its
#   D1 database and its R2 bucket (never the account-wide production token), and the token is
#   given only to the steps that call Cloudflare;
# - every action is pinned to a commit SHA;
# - dependencies are installed with --ignore-scripts (the build needs no install script);
# - without the secrets (a fork, or a repository that has not set them up) it skips with a notice.
on:
  pull_request:
    types: [opened, synchronize, reopened]

permissions:
  contents: read

concurrency:
  group: preview-${{ github.event.pull_request.number }}
  cancel-in-progress: true

jobs:
  preview:
    # Pull requests from forks get no secrets, so they get no preview.
    if: github.event.pull_request.head.repo.full_name == github.repository
    runs-on: ubuntu-latest
    timeout-minutes: 15
    environment: preview
    permissions:
      contents: read
      pull-requests: write
    env:
      HAS_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN != '' && secrets.CLOUDFLARE_ACCOUNT_ID != '' }}
      WRANGLER_SEND_METRICS: "false"
      ASTRO_TELEMETRY_DISABLED: "1"
    steps:
      - name: No preview without its secrets
        if: env.HAS_TOKEN != 'true'
        run: echo "::notice title=No preview::Set CLOUDFLARE_PREVIEW_API_TOKEN and CLOUDFLARE_ACCOUNT_ID in the preview environment to get preview deployments."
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
        run: npm ci --ignore-scripts --no-audit --no-fund
      - if: env.HAS_TOKEN == 'true'
        run: node_modules/.bin/tsx scripts/build.ts
      - name: The pull request's own database
        if: env.HAS_TOKEN == 'true'
        run: |
          name="tessera-pr-${PR_NUMBER}"
          find_id() { npx wrangler d1 list --json | node -e 'const n = process.argv[1]; let t = ""; process.stdin.on("data", (d) => (t += d)).on("end", () => { const db = JSON.parse(t).find((d) => d.name === n); process.stdout.write(db ? db.uuid : ""); });' "$name"; }
          id=$(find_id)
          if [ -z "$id" ]; then
            npx wrangler d1 create "$name" > /dev/null
            id=$(find_id)
          fi
          node_modules/.bin/tsx scripts/ci/preview-config.ts "$PR_NUMBER" "$id"
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
          PR_NUMBER: ${{ github.event.pull_request.number }}
      - name: Apply migrations to the pull request's database
        if: env.HAS_TOKEN == 'true'
        run: npx wrangler d1 migrations apply DB --remote --env preview
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
      - name: Seed the demo data and demo accounts
        if: env.HAS_TOKEN == 'true'
        run: node_modules/.bin/tsx scripts/ci/preview-seed.ts
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
          TESSERA_PASSWORD_PEPPER: ${{ secrets.PREVIEW_PASSWORD_PEPPER }}
          TESSERA_TOTP_KEY: ${{ secrets.PREVIEW_TOTP_KEY }}
          PREVIEW_DEMO_PASSWORD: ${{ secrets.PREVIEW_DEMO_PASSWORD }}
          PREVIEW_DEMO_TOTP: ${{ secrets.PREVIEW_DEMO_TOTP }}
      - name: Upload a preview version
        if: env.HAS_TOKEN == 'true'
        id: upload
        run: |
          npx wrangler versions upload --env preview --preview-alias "pr-${PR_NUMBER}" | tee upload.log
          url=$(grep -oE 'https://pr-[A-Za-z0-9.-]+\.workers\.dev' upload.log | head -n 1)
          echo "url=${url}" >> "$GITHUB_OUTPUT"
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
          PR_NUMBER: ${{ github.event.pull_request.number }}
      - name: Post or update the preview comment
        if: env.HAS_TOKEN == 'true' && steps.upload.outputs.url != ''
        run: |
          marker='<!-- tessera-preview -->'
          body="${marker}
          Preview deployment: ${PREVIEW_URL} (commit ${HEAD_SHA}), with its own database.
          Sign in as demo-admin, demo-clinician or demo-viewer with the preview demo password (and, for demo-admin, a code from the preview demo TOTP secret); both are kept as secrets of the preview environment."
          existing=$(gh api "repos/${GITHUB_REPOSITORY}/issues/${PR_NUMBER}/comments" --paginate --jq ".[] | select(.body | startswith(\"${marker}\")) | .id" | head -n 1)
          if [ -n "$existing" ]; then
            gh api --method PATCH "repos/${GITHUB_REPOSITORY}/issues/comments/${existing}" -f body="$body" > /dev/null
          else
            gh pr comment "$PR_NUMBER" --repo "$GITHUB_REPOSITORY" --body "$body"
          fi
        env:
          GH_TOKEN: ${{ github.token }}
          PR_NUMBER: ${{ github.event.pull_request.number }}
          PREVIEW_URL: ${{ steps.upload.outputs.url }}
          HEAD_SHA: ${{ github.event.pull_request.head.sha }}
