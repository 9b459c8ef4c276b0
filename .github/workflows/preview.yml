name: preview

# Each pull request from this repository gets its own preview deployment: migrations applied to the
# preview database, then a Worker version with the alias pr-<number>, and one comment on the pull
# request that is updated at every push.
#
# Hardening (security review):
# - the job runs only after approval: the `preview` GitHub environment must require reviewers;
# - it uses a token of its own, CLOUDFLARE_PREVIEW_API_TOKEN, limited to the preview Worker, its
#   D1 database and its R2 bucket (never the account-wide production token), and the token is
#   given only to the steps that call Cloudflare;
# - every action is pinned to a commit SHA;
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
        run: npm ci --no-audit --no-fund
      - if: env.HAS_TOKEN == 'true'
        run: npm run build
      - name: Apply migrations to the preview database
        if: env.HAS_TOKEN == 'true'
        run: npx wrangler d1 migrations apply DB --remote --env preview
        env:
          CLOUDFLARE_API_TOKEN: ${{ secrets.CLOUDFLARE_PREVIEW_API_TOKEN }}
          CLOUDFLARE_ACCOUNT_ID: ${{ secrets.CLOUDFLARE_ACCOUNT_ID }}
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
          Preview deployment: ${PREVIEW_URL} (commit ${HEAD_SHA})"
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
