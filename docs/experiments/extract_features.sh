#!/usr/bin/env bash
# Extract thesis-all features for ds2 walk/run (7 styles) and ds1 walk/run/dash (all 15 styles).
B=../shared/data/bandai-namco-research-motiondataset/dataset
out=/tmp/xs/feat; mkdir -p $out
ls $B/Bandai-Namco-Research-Motiondataset-2/data/dataset-2_{walk,run}_*.bvh.gz $B/Bandai-Namco-Research-Motiondataset-1/data/dataset-1_{walk,run,dash}_*.bvh.gz > /tmp/xs/files
cat /tmp/xs/files | xargs -P 2 -I{} sh -c 'f={}; n=$(basename $f .bvh.gz); ./target/release/motif features $f --joints all --filter butter4:6 --zero-phase > '$out'/$n.csv; zcat $f | grep -A2 "JOINT Hips" | grep OFFSET | head -1 > '$out'/$n.offset'
