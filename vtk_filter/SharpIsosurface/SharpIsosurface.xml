<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="SharpIsosurface" class="vtkSharpIsosurface" label="Sharp Isosurface (SHREC)">
      <Documentation
        short_help="Isosurface of image data with sharp edges and corners kept (SHREC)."
        long_help="Extracts the isosurface of a point scalar array of image data with its sharp edges and corners kept, by the SHREC algorithm: vertices placed on the sharp features, a well-spaced subset selected and the grid cubes around them merged.">
Sharp Isosurface (SHREC) extracts the isosurface of a point scalar array of
image data, as Contour does, but places the mesh vertices on the sharp edges
and corners of machined parts (CT scans, CAD-derived volumes) instead of
rounding or notching them: a sharp edge becomes one chain of mesh edges and
a corner one vertex. The output's point array FeatureKind marks each vertex
as smooth (0), on a sharp edge (1) or a corner (2). Gradients come from a
point vector array (exact gradients) or are computed from the scalars
(reliable gradients, for scans). In parallel, each process extracts a slab
of z layers with ghost layers and keeps the triangles it owns, so that the
pieces together are exactly the serial surface.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData" />
        </DataTypeDomain>
        <InputArrayDomain name="input_scalars" attribute_type="point" number_of_components="1" />
        <InputArrayDomain name="input_vectors" attribute_type="point" number_of_components="3" optional="1" />
        <Documentation>Image data (a volume) with point scalars.</Documentation>
      </InputProperty>
      <StringVectorProperty name="SelectInputScalars" label="Contour By"
        command="SetInputArrayToProcess" number_of_elements="5" element_types="0 0 0 0 2"
        default_values="0">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The point scalar array whose isosurface is extracted.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="IsoValue" label="Isovalue" command="SetIsoValue"
        number_of_elements="1" default_values="0">
        <ArrayRangeDomain name="range" default_mode="mid">
          <RequiredProperties>
            <Property name="Input" function="Input" />
            <Property name="SelectInputScalars" function="ArraySelection" />
          </RequiredProperties>
        </ArrayRangeDomain>
        <Documentation>The isovalue; by default the middle of the array's range.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Method" command="SetMethod" number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="SHREC" />
          <Entry value="1" text="Dual contouring" />
          <Entry value="2" text="MergeSharp" />
          <Entry value="3" text="Marching Cubes" />
        </EnumerationDomain>
        <Documentation>SHREC keeps sharp edges and corners; dual contouring, MergeSharp and Marching Cubes are there to compare with.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="GradientSource" command="SetGradientSource" number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Input array" />
          <Entry value="1" text="Reliable" />
          <Entry value="2" text="Central" />
        </EnumerationDomain>
        <Documentation>Where the gradients that place vertices on sharp features come from. Reliable gradients are computed from the scalars and left out near sharp features, where differences are wrong; an input array of exact gradients is best for synthetic or CAD-derived volumes.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="SelectInputVectors" label="Gradients"
        command="SetInputArrayToProcess" number_of_elements="5" element_types="0 0 0 0 2"
        default_values="1" panel_visibility="advanced">
        <ArrayListDomain name="array_list" attribute_type="Vectors" input_domain_name="input_vectors">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility" property="GradientSource" value="0" />
        </Hints>
        <Documentation>The 3-component point array of gradients, used when the gradient source is the input array.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="GradientNeighborhood" label="Gradient Neighbourhood"
        command="SetGradientNeighborhood" number_of_elements="1" default_values="0"
        panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic (3 exact, 7 computed)" />
          <Entry value="3" text="3 x 3 x 3" />
          <Entry value="5" text="5 x 5 x 5" />
          <Entry value="7" text="7 x 7 x 7" />
          <Entry value="9" text="9 x 9 x 9" />
        </EnumerationDomain>
        <Documentation>The k x k x k neighbourhood whose gradients fit each vertex. Computed gradients need 7 or 9 to find enough of them near sharp features.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="SingularValueThreshold" command="SetSingularValueThreshold"
        number_of_elements="1" default_values="0" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>Singular values of a cube's gradient planes at most this fraction of the largest count as zero, which decides between corner, edge and smooth (0 keeps the default, 0.1).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Inside" command="SetInside" number_of_elements="1" default_values="0"
        panel_visibility="advanced">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Automatic" />
          <Entry value="1" text="Below the isovalue" />
          <Entry value="2" text="Above the isovalue" />
        </EnumerationDomain>
        <Documentation>Which side of the isovalue is the solid, so triangles face away from it. Automatic takes the side that touches the volume's boundary less.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="ComputeNormals" command="SetComputeNormals" number_of_elements="1"
        default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Add the triangles' normals as cell data, which keeps sharp edges sharp when shaded.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="GhostLayers" command="SetGhostLayers" number_of_elements="1"
        default_values="16" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="256" />
        <Documentation>In parallel, the z layers each process reads beyond its own slab: what the algorithm needs to give the same triangles as a serial run (16 is enough for most volumes).</Documentation>
      </IntVectorProperty>
      <Hints>
        <Visibility replace_input="2" />
        <ShowInMenu category="Alphabetical" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
