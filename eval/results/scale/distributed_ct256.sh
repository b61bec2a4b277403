cd /tmp/dtest
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
P=/work/main/build/release/src/peakcast
for mode in postclass peak-chord; do
$P render ctraw.json --mode $mode --size 256x256 --threads 1 -q --no-png -o one_$mode.exr
python3 -c "import json;d=json.load(open('one_$mode.json'));print('one $mode', d['timings']['load_seconds'], d['stats']['wall_seconds'])"
for k in 1 2 3 4; do
mpirun --oversubscribe -n $k $P render ctraw.json --mode $mode --size 256x256 --threads 1 --distributed -q --no-png -o d${k}_$mode.exr
python3 - $k $mode <<'PY'
import json,sys
k,mode=sys.argv[1:]
d=json.load(open(f'd{k}_{mode}.json'))['distributed']
pr=d['per_rank']
print(mode,k,'render_max',round(max(r['render_seconds'] for r in pr),3),'render_sum',round(sum(r['render_seconds'] for r in pr),3),'composite',round(max(r['composite_seconds'] for r in pr),4),'bytes',d['bytes_moved'],'volMB',[round(r['volume_bytes']/2**20,1) for r in pr],'rssMB',round(d['max_rss_bytes_per_rank']/2**20,1),'load',round(max(r['load_seconds'] for r in pr),2))
PY
$P compare one_$mode.exr d${k}_$mode.exr 2>&1 | grep "max abs"
done; done
